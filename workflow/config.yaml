# Defaults of workflow/Snakefile; override with --config key=value.
study: study          # participants table, folder with participants.tsv, or SUBJECTS_DIR
out: cohort-out       # output folder: OUT/cohort.h5 and OUT/subjects/<id>/
gcmap: gcmap          # the gcmap executable
extra: ""             # options for every gcmap call, e.g. "--template fsaverage --labels aparc --method intrinsic"
subjects: ""          # comma-separated subject ids (default: the study table)
