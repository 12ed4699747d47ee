"""Identification: which effect is missing and how sure — fits, the diagnosis and its verdict,
the completeness test, outside-library rivals, signatures, the ladder, profile likelihoods."""
