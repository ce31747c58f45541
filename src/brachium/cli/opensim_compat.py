"""``brachium opensim-compat``: let OpenSim 4.6 and brachium share one Python process."""

from __future__ import annotations

import typer

from .. import opensim_compat
from .errors import command
from .main import app


@command(app, "opensim-compat")
def opensim_compat_command(
    check: bool = typer.Option(False, "--check", help="Only say whether they clash."),
    undo: bool = typer.Option(False, "--undo", help="Put OpenSim's library names back."),
):
    """Give OpenSim's bundled CasADi its own library name so that `import opensim` and
    `import brachium` work in one process, in either order (once per installation; needs
    patchelf, which the opensim extra installs).

    Example: brachium opensim-compat
    """
    if check:
        found = opensim_compat.inspect()
    elif undo:
        found = opensim_compat.undo()
    else:
        found = opensim_compat.share_process()
    typer.echo(f"{found.folder}: {found.state} ({len(found.own)} of OpenSim's libraries link "
               f"{opensim_compat.OWN_NAME}, {len(found.sharing)} "
               f"{opensim_compat.SHARED_NAME})")
    if check and found.sharing:
        raise typer.Exit(1)
