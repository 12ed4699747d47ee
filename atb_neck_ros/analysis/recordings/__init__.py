"""Recordings: a live recording read back — its passes, holes in its streams (stamp gaps),
the replay summary."""
