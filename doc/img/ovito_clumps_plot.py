import numpy as np, matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Circle
from demsph import ovito
snap = ovito.read_h5_dump("clumps.h5")[0][2]
sph = ovito.read_text_dump("spheres.dump")[0][2]
cmap = plt.get_cmap("tab20")
fig, axes = plt.subplots(1, 2, figsize=(10, 4.6))
for ax, title, data, key in [(axes[0], "dump of the clump atoms: bounding spheres R + a", snap, "id"),
                             (axes[1], "python -m demsph.ovito: each clump as its two spheres", sph, "mol")]:
    order = np.argsort(-data["y"])            # painter's algorithm, viewed along +y
    for i in order:
        c = cmap(int(data[key][i]) % 20)
        ax.add_patch(Circle((1e3 * data["x"][i], 1e3 * data["z"][i]), 1e3 * data["radius"][i],
                            facecolor=c, edgecolor="k", linewidth=0.6))
    ax.set_xlim(0, 20); ax.set_ylim(0, 13.5); ax.set_aspect("equal")
    ax.set_xlabel("x (mm)"); ax.set_ylabel("z (mm)"); ax.set_title(title, fontsize=10)
fig.suptitle("57 clumps (D = 4.5 mm, 80 % overlap) after deposition, side view, coloured by clump",
             fontsize=11)
fig.tight_layout()
fig.savefig("/work/wt-h5/doc/img/ovito_clumps.png", dpi=90)
