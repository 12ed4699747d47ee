"""Design questions asked of a fitted model: the helmet envelope (SPEC §8.6)."""
