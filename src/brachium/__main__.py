"""``python -m brachium``: the ``brachium`` command."""

from .cli.main import app

app(prog_name="brachium")
