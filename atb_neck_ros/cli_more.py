"""Subcommands added by later capabilities (kept out of cli.py so each stays small)."""


def add_commands(sub) -> None:
    return None
