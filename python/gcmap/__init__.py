"""gcmap: graph-constrained surface mapping.

Read surfaces and labels, prepare a labelled surface (cut to a disk, clean regions), extract its atlas graph, map it
onto the unit disk with the graph as straight lines and convex regions, and register two surfaces through their
graphs. Arrays are numpy: vertices float64 (n, 3), faces int32 (m, 3), label ids int32 (n,).

    >>> import nibabel as nib, gcmap
    >>> v, f = nib.freesurfer.read_geometry("lh.white")
    >>> ids, ctab, names = nib.freesurfer.read_annot("lh.aparc.annot")
    >>> src = gcmap.prepare(v, f, gcmap.labels_from_nibabel_annot(ids, ctab, names))
    >>> m = gcmap.map_surface(src)              # m.uv, m.input_uv, m.report
"""
from ._gcmap import (  # noqa: F401  (the public API)
    Correspondence,
    Error,
    InvalidInputError,
    IoError,
    Labels,
    PlanarMap,
    PreparedSurface,
    Registration,
    SolverError,
    Surface,
    TopologyError,
    atlas_graph,
    map_surface,
    prepare,
    read_correspondence,
    read_labels,
    read_landmarks,
    read_surface,
    read_values,
    register_prepared,
    write_labels,
    write_surface,
    write_values,
)
from ._gcmap import has_cohort, has_morph  # noqa: E402

if has_morph:
    from ._gcmap import FaceMorph, ImageMorph, morph_faces, morph_images  # noqa: F401
if has_cohort:
    from ._gcmap import group_maps, read_cohort, register_cohort  # noqa: F401

__all__ = [
    "Correspondence", "Error", "InvalidInputError", "IoError", "Labels", "PlanarMap", "PreparedSurface",
    "Registration", "SolverError", "Surface", "TopologyError", "atlas_graph", "labels_from_nibabel_annot",
    "labels_from_gifti", "map_surface", "prepare", "read_correspondence", "read_labels", "read_landmarks", "read_surface",
    "read_values", "register", "register_prepared", "write_labels", "write_surface", "write_values",
] + (["FaceMorph", "ImageMorph", "morph_faces", "morph_images"] if has_morph else []) + (
    ["group_maps", "read_cohort", "register_cohort"] if has_cohort else [])


def labels_from_nibabel_annot(ids, ctab, names):
    """gcmap.Labels from what ``nibabel.freesurfer.read_annot`` returns.

    ids: (n,) row indices into ctab (-1 unlabelled); ctab: (k, 5) r, g, b, transparency, annotation value;
    names: k names (bytes or str). Label ids become the row indices, as gcmap's own .annot reader gives them.
    """
    import numpy as np

    table = []
    for i, name in enumerate(names):
        r, g, b, t = (int(x) for x in ctab[i, :4])
        table.append((i, name.decode() if isinstance(name, bytes) else str(name), [r, g, b, 255 - t]))
    return Labels(np.asarray(ids, dtype=np.int32), table)


def labels_from_gifti(label_img):
    """gcmap.Labels from a ``nibabel.gifti.GiftiImage`` label file (its first data array and label table)."""
    import numpy as np

    table = []
    for lab in label_img.labeltable.labels:
        rgba = [int(round(255 * c)) if c is not None else 0 for c in (lab.red, lab.green, lab.blue, lab.alpha)]
        table.append((int(lab.key), lab.label, rgba))
    return Labels(np.asarray(label_img.darrays[0].data, dtype=np.int32), table)


def register(source_vertices, source_faces, source_labels, target_vertices, target_faces, target_labels,
             method="intrinsic", cut=(), relax_range=2):
    """Registers a source onto a target surface through their atlas graphs (as ``gcmap register``).

    Returns a gcmap.Registration whose ``correspondence`` carries target data to the source's input vertices:
    ``reg.correspondence.transfer_labels(target_ids)`` or ``.transfer_values(target_values)``.
    """
    from ._gcmap import register_arrays

    return register_arrays(source_vertices, source_faces, source_labels, target_vertices, target_faces,
                           target_labels, list(cut), method, relax_range)
