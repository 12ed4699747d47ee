"""Launch-style tests run real processes over real DDS. None is rerun on failure: a test that
misses a deadline on a busy machine is a race to find and close (wait for the condition, not
for a time), or is skipped by name with its reason."""
