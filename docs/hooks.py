"""MkDocs hooks: the command-line reference page, generated from the typer app (so it cannot
drift from the code), and the changelog, included from CHANGELOG.md."""

from __future__ import annotations

from pathlib import Path

import typer
from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[1]


def on_files(files, config):
    files.append(File.generated(config, "reference/cli.md", content=cli_page()))
    files.append(File.generated(config, "changelog.md",
                                content=(ROOT / "CHANGELOG.md").read_text()))
    return files


def cli_page() -> str:
    """Markdown: ``brachium --help`` and every command's ``--help``, as plain text."""
    from brachium.cli.main import app

    lines = ["# Command-line reference", "",
             "Generated from `brachium --help` and each command's `--help`.", ""]
    _describe(typer.main.get_command(app), ["brachium"], None, lines)
    return "\n".join(lines)


def _describe(command, path: list[str], parent, lines: list[str]) -> None:
    command.rich_markup_mode = None          # click's plain formatting, not typer's boxes
    ctx = command.context_class(command, parent=parent, info_name=path[-1],
                                terminal_width=100, max_content_width=100)
    level = "#" * min(len(path) + 1, 4)
    lines += [f"{level} `{' '.join(path)}`", "", "```text", command.get_help(ctx).rstrip(),
              "```", ""]
    if hasattr(command, "list_commands"):
        for name in command.list_commands(ctx):
            sub = command.get_command(ctx, name)
            if sub is not None and not sub.hidden:
                _describe(sub, [*path, name], ctx, lines)
