"""``brachium cache info|clear|warm``: see, empty and pre-build the cache of compiled code."""

from __future__ import annotations

import time

import typer

from ..loading import load_model
from ..native import cache
from .errors import command
from .main import MODEL_HELP, BrachiumGroup, app

cache_app = typer.Typer(cls=BrachiumGroup, no_args_is_help=True,
                        help="The cache of compiled code ($BRACHIUM_CACHE).")
app.add_typer(cache_app, name="cache")


def _megabytes(size: int) -> str:
    return f"{size / 1e6:.1f} MB"


PRUNE_DAYS = 30


def _entries(n: int) -> str:
    return f"{n} entr{'y' if n == 1 else 'ies'}"


@command(cache_app)
def info():
    """Where the cache is, this machine's environment, and what it holds.

    Example: brachium cache info
    """
    root, key = cache.cache_dir(), cache.environment_key()
    typer.echo(f"cache {root}  (set {cache.CACHE} to move it)")
    environment = cache.environment()
    typer.echo(f"this environment {key}: casadi {environment['casadi']}, "
               f"{environment['compiler']}, cpu {environment['cpu']}")
    found = cache.entries(root)
    own = [(path, record) for env, path, record in found if env == key]
    typer.echo(f"  {_entries(len(own))}, {_megabytes(sum(p.stat().st_size for p, _ in own))}")
    for path, record in own:
        built = f"built in {record['seconds']:.1f} s" if "seconds" in record else "no record"
        typer.echo(f"  {path.name}  {_megabytes(path.stat().st_size)}  {built}  "
                   f"{record.get('what', '')}")
    stale = cache.unused(PRUNE_DAYS, root)
    if stale:
        size = sum(f.stat().st_size for r in stale for f in cache.entry_files(r))
        typer.echo(f"  {_entries(len(stale))} not used for {PRUNE_DAYS} days, {_megabytes(size)}"
                   " (brachium cache prune)")
    others = [path for env, path, _ in found if env != key]
    if others:
        typer.echo(f"other environments: {len({p.parent.name for p in others})} "
                   f"({_entries(len(others))}, {_megabytes(sum(p.stat().st_size for p in others))}"
                   "), not used here")


@command(cache_app)
def prune(days: float = typer.Option(PRUNE_DAYS, "--days", min=0.0,
                                     help="Remove what was not used for this many days.")):
    """Remove the entries not used for --days days (every environment): those of older
    brachium versions, of models no longer used, of other machines.

    Example: brachium cache prune --days 30
    """
    removed, freed = cache.prune(days)
    typer.echo(f"pruned {cache.cache_dir()}: {removed} entries not used for {days:g} days, "
               f"{_megabytes(freed)} freed")


@command(cache_app)
def clear():
    """Remove everything in the cache (every environment).

    Example: brachium cache clear
    """
    freed = cache.clear()
    typer.echo(f"cleared {cache.cache_dir()}: {_megabytes(freed)} freed")


@command(cache_app)
def warm(model: str = typer.Argument(..., help=MODEL_HELP),
         forward: bool = typer.Option(False, "--forward", help="Also the forward simulation's "
                                      "right-hand side (default settings; ~1.5 min for arm26).")):
    """Build a model's compiled muscle geometry now (lengths and moment arms), static
    optimization's muscle strengths and, with --forward, the forward simulation's right-hand
    side, so that later processes run compiled code by default.

    Example: brachium cache warm ../shared/reference/models/arm26.osim
    """
    from ..compile import compile_model

    started = time.perf_counter()
    m = load_model(model)
    compiled = compile_model(m, jit=True)
    typer.echo(f"{m.name}: muscle geometry ready ({compiled.backend}) in "
               f"{time.perf_counter() - started:.1f} s; cache {cache.cache_dir()}")
    if _warm_strength(m):
        typer.echo(f"{m.name}: static optimization's muscle strengths ready in "
                   f"{time.perf_counter() - started:.1f} s")
    if forward:
        from ..motion.forward import _native_library

        _native_library(m, True, ())
        typer.echo(f"{m.name}: the forward right-hand side ready in "
                   f"{time.perf_counter() - started:.1f} s")


def _warm_strength(model) -> bool:
    """Compile static optimization's rigid-tendon strengths of the model's muscles where they
    are defined and this machine runs four-lane code; whether it did."""
    from ..errors import ModelError
    from ..load_sharing.strength import _native_strength

    try:
        return _native_strength(tuple(model.muscles)) is not None
    except ModelError:                     # a muscle family without rigid-tendon strength
        return False
