"""Evaluation: a config run on a bag (runs), its channels, what the record does not measure,
errors and ratings (metrics, ISO/TS 18571, CFC filters, the record's own frames)."""
