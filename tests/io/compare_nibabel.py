#!/usr/bin/env python3
"""Compares gcmap's reads of every FreeSurfer and GIfTI file in the shared data with Debian's nibabel, array by array.

Exit codes: 0 agreement, 1 disagreement, 77 skipped (no data, unless GCMAP_REQUIRE_DATA=1).
Run it with the interpreter in CMake's GCMAP_PYTHON (Debian's, which has numpy and nibabel), as ctest does."""
import argparse, glob, json, os, subprocess, sys, tempfile

import numpy as np
import nibabel as nib


def dump(gcmap, path, tmp):
    out = os.path.join(tmp, "dump.json")
    subprocess.run([gcmap, "dump", path, "-o", out], check=True)
    with open(out) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gcmap", required=True)
    ap.add_argument("--data", required=True)
    a = ap.parse_args()
    data = os.environ.get("GCMAP_DATA") or a.data
    if not os.path.isdir(os.path.join(data, "fsaverage5")):
        if os.environ.get("GCMAP_REQUIRE_DATA") == "1":
            print(f"GCMAP_REQUIRE_DATA=1 but no data at {data}")
            return 1
        print(f"skipped: no data at {data}")
        return 77
    failures, checked = [], 0
    with tempfile.TemporaryDirectory() as tmp:
        surfaces = glob.glob(f"{data}/fsaverage5/surf/lh.*") + glob.glob(f"{data}/fsaverage3/surf/lh.[pw]*")
        surfaces = [s for s in surfaces if not s.endswith("thickness")]
        for s in sorted(surfaces):
            v, f = nib.freesurfer.read_geometry(s)
            d = dump(a.gcmap, s, tmp)
            ok = np.array_equal(np.array(d["vertices"]), v.astype(np.float64)) and np.array_equal(np.array(d["faces"]), f)
            checked += 1
            if not ok:
                failures.append(s)
        for s in sorted(glob.glob(f"{data}/fsaverage3/surf/lh.thickness")):
            ref = nib.freesurfer.read_morph_data(s)
            d = dump(a.gcmap, s, tmp)
            checked += 1
            if not np.array_equal(np.array(d["values"]), ref.astype(np.float64)):
                failures.append(s)
        for s in sorted(glob.glob(f"{data}/fsaverage5/label/*.annot")):
            labels, ctab, names = nib.freesurfer.read_annot(s)
            d = dump(a.gcmap, s, tmp)
            ours = {e["id"]: e for e in d["table"]}
            ids = np.array(d["ids"])
            # nibabel returns row indices into its table; compare names and colours per vertex.
            ref_names = np.array([names[i].decode() if i >= 0 else "" for i in labels])
            our_names = np.array([ours[i]["name"] if i in ours else "" for i in ids])
            ref_rgb = np.array([ctab[i, :3] if i >= 0 else [-1, -1, -1] for i in labels])
            our_rgb = np.array([ours[i]["rgba"][:3] if i in ours else [-1, -1, -1] for i in ids])
            checked += 1
            if not (np.array_equal(ref_names, our_names) and np.array_equal(ref_rgb, our_rgb)):
                failures.append(s)
        giftis = glob.glob(f"{data}/fsLR-32k/surfaces/*.gii") + glob.glob(f"{data}/enigma_toolbox/surfaces/*.gii")
        for s in sorted(giftis):
            g = nib.load(s)
            v = g.agg_data("NIFTI_INTENT_POINTSET")
            f = g.agg_data("NIFTI_INTENT_TRIANGLE")
            d = dump(a.gcmap, s, tmp)
            checked += 1
            if not (np.array_equal(np.array(d["vertices"]), v.astype(np.float64)) and np.array_equal(np.array(d["faces"]), f)):
                failures.append(s)
        for s in sorted(glob.glob(f"{data}/fsLR-32k/parcellations/*.label.gii")):
            g = nib.load(s)
            ref = g.darrays[0].data.astype(np.int64)
            table = g.labeltable.get_labels_as_dict()
            d = dump(a.gcmap, s, tmp)
            ours = {e["id"]: e["name"] for e in d["table"]}
            checked += 1
            if not np.array_equal(np.array(d["ids"]), ref) or any(ours.get(k) != n for k, n in table.items()):
                failures.append(s)
        # What gcmap writes as GIfTI reads back in nibabel as the source it came from (our own serializer).
        white, annot = f"{data}/fsaverage5/surf/lh.white", f"{data}/fsaverage5/label/lh.aparc_mics.annot"
        out_s, out_l = os.path.join(tmp, "w.surf.gii"), os.path.join(tmp, "w.label.gii")
        subprocess.run([a.gcmap, "convert", white, out_s], check=True, stdout=subprocess.DEVNULL)
        subprocess.run([a.gcmap, "convert", annot, out_l], check=True, stdout=subprocess.DEVNULL)
        v, f = nib.freesurfer.read_geometry(white)
        g = nib.load(out_s)
        checked += 1
        if not (np.array_equal(g.agg_data("NIFTI_INTENT_POINTSET"), v.astype(np.float32)) and
                np.array_equal(g.agg_data("NIFTI_INTENT_TRIANGLE"), f)):
            failures.append(out_s + " (written by gcmap)")
        labels, ctab, names = nib.freesurfer.read_annot(annot)
        gl = nib.load(out_l)
        table = gl.labeltable.get_labels_as_dict()
        ref_names = [names[i].decode() if i >= 0 else "" for i in labels]
        our_names = [table.get(int(k), "") for k in gl.darrays[0].data]
        checked += 1
        if ref_names != our_names:
            failures.append(out_l + " (written by gcmap)")
    for f in failures:
        print("disagreement with nibabel:", f)
    print(f"{checked - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
