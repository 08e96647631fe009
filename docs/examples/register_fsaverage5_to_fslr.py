"""Notebook-style example: register fsaverage5 onto fs_LR 32k through their Desikan-Killiany graphs, carry the fs_LR
labels back to fsaverage5, and plot both on fsaverage5's intrinsic map with matplotlib.

    PYTHONPATH=build/python /usr/bin/python3 docs/examples/register_fsaverage5_to_fslr.py ../shared/data out.png
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import nibabel as nib
import numpy as np
from matplotlib.collections import PolyCollection

import gcmap

data, out = sys.argv[1], sys.argv[2]
# Inputs straight from nibabel.
v, f = nib.freesurfer.read_geometry(f"{data}/fsaverage5/surf/lh.white")
src_labels = gcmap.labels_from_nibabel_annot(*nib.freesurfer.read_annot(f"{data}/fsaverage5/label/lh.aparc_mics.annot"))
tv, tf = nib.load(f"{data}/fsLR-32k/surfaces/fsLR-32k.L.surf.gii").agg_data(("pointset", "triangle"))
tgt_labels = gcmap.labels_from_gifti(nib.load(f"{data}/fsLR-32k/parcellations/aparc-aseg_conte69_lh.label.gii"))

# Registration (refinement, intrinsic maps, h, relaxation) and transfer of the target's labels.
reg = gcmap.register(v, f, src_labels, tv.astype(float), tf, tgt_labels)
print({k: reg.report[k] for k in ("method", "seconds", "flipped_faces")})
moved = reg.correspondence.transfer_labels(tgt_labels.ids)

# The source's own intrinsic map as the canvas.
m = gcmap.map_surface(gcmap.prepare(v, f, src_labels))
uv = m.input_uv
keep = ~np.isnan(uv[:, 0])
tri = f[keep[f].all(axis=1)]


def colours(labels, ids):
    table = {i: np.array(rgba[:3]) / 255 for i, _, rgba in labels.table}
    return np.array([table.get(i, np.array([0.8, 0.8, 0.8])) for i in ids])


fig, axes = plt.subplots(1, 2, figsize=(11, 5.6))
for ax, labels, ids, title in ((axes[0], src_labels, src_labels.ids, "fsaverage5 DK (its own)"),
                               (axes[1], tgt_labels, moved, "fs_LR DK carried onto fsaverage5")):
    rgb = colours(labels, ids)
    ax.add_collection(PolyCollection(uv[tri], facecolors=rgb[tri[:, 0]], edgecolors="face", linewidths=0.2))
    ax.set_xlim(-1.02, 1.02)
    ax.set_ylim(-1.02, 1.02)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(title)
agree = np.mean([src_labels.name_of(a) == tgt_labels.name_of(b) for a, b in zip(src_labels.ids[keep], moved[keep])])
fig.suptitle(f"gcmap.register: vertex label agreement {agree:.3f} (intrinsic map of fsaverage5)")
fig.savefig(out, dpi=110, bbox_inches="tight")
print("wrote", out, "agreement", round(agree, 4))
