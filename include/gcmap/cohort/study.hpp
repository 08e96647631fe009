#pragma once
// A cohort study: a template and subjects with their FreeSurfer-layout files, from a participants table, a
// SUBJECTS_DIR with a subject list, or a folder written by `gcmap synth --cohort`.
#include <map>
#include <string>
#include <vector>

namespace gcmap {

struct StudySubject {
  std::string id, group;  ///< participant_id; group "" when unknown
  std::string dir;        ///< subject folder (surf/, label/)
  std::map<std::string, double>
      covariates;  ///< numeric covariates (sex coded 0 = M, 1 = F); NaN when missing
  /// Files found, by key: white, smoothwm, pial, sphere.reg, labels, thickness, area, area.pial, area.mid,
  /// curv, sulc, volume, truth (a synthetic subject's truth.csv).
  std::map<std::string, std::string> files;
};

struct Study {
  std::string root;
  StudySubject template_subject;
  std::vector<StudySubject> subjects;  ///< the template is not among them unless the table lists it
  std::vector<std::string> covariate_names;
};

struct StudyOptions {
  std::string template_id;  ///< "" : "base" in a synth folder, else the first subject
  std::string hemi = "lh";
  std::string labels = "aparc";  ///< label/HEMI.LABELS.annot (or .label.gii)
  std::string subjects_dir;      ///< subject folders (default: the table's folder)
  std::vector<std::string>
      subject_list;  ///< with a SUBJECTS_DIR: the subjects (default: every folder with surf/)
};

/// `path` is a participants table (.tsv/.csv: participant_id, optional group, numeric covariates, and
/// optional file columns named like the keys above), a folder holding participants.tsv (a synth --cohort
/// folder), or a SUBJECTS_DIR. Files are looked up as DIR/surf/HEMI.NAME (FreeSurfer binary, or .surf.gii /
/// .shape.gii). Missing files are left out here (a subject without a white surface fails when processed,
/// naming the file). Throws IoError for an unreadable table or an unknown template.
Study load_study(const std::string& path, const StudyOptions& options = {});

/// Fills `files` of one subject folder (used by load_study).
void find_subject_files(StudySubject& s, const StudyOptions& options);

}  // namespace gcmap
