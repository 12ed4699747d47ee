"""Reporting: what a person reads — the HTML report and its sections, figures embedded in it,
numbers in words (wording)."""
