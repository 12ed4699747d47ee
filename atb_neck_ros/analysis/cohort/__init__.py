"""Cohort work: many records at once — batch compare/fit, populations of subjects and their
statistics, response corridors of a group."""
