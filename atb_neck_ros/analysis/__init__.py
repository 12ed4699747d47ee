"""Analysis: what a bag and a model say together, in rooms by role (docs/design.md §10).

- ``evaluation``: a config run on a bag (``runs``), its channels and what the record does not
  measure, errors and ratings (metrics, ISO/TS 18571, CFC filters, the record's own frames).
- ``identification``: which effect is missing — fits, the diagnosis and its verdict, the
  completeness test, outside-library rivals, signatures, the ladder, profile likelihoods.
- ``recordings``: a live recording read back — its passes, stamp gaps, the replay summary.
- ``cohort``: many records — batch work, populations of subjects, response corridors.
- ``reporting``: what a person reads — the HTML report, its figures, numbers in words.
- ``pool``: the one worker pool a command uses (identification and cohort share it).

No rclpy here; files only where a module says so (reporting writes pages)."""
