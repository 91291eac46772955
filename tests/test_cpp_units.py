"""Run the C++ unit tests of the stateless physics (tests/cpp/test_pure_functions.cpp)."""
import subprocess

from conftest import ROOT


def test_cpp_pure_functions():
    exe = ROOT / "build" / "demsph_unit_tests"
    assert exe.exists(), "build it with tools/setup.sh (CMake option DEMSPH_BUILD_TESTS)"
    p = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    print(p.stdout)
    assert p.returncode == 0, p.stdout
    assert " 0 failed" in p.stdout
