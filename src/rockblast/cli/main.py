"""``rockblast`` command group. Each command family lives in its own module."""

from __future__ import annotations

import importlib

import click

from rockblast import __version__

# Modules that add commands to the group; each defines ``register(group)``.
COMMAND_MODULES = [
    "rockblast.cli.design_cmds",
    "rockblast.cli.materials_cmds",
    "rockblast.cli.ballistics_cmds",
    "rockblast.cli.material_test_cmds",
    "rockblast.cli.run_cmds",
    "rockblast.cli.study_cmds",
    "rockblast.cli.examples_cmds",
    "rockblast.cli.export_cmds",
]


class _Group(click.Group):
    """With ``--json`` on the command line, a usage error (a missing file, a bad option) is
    the one JSON object on stdout too, with exit status 2 (cli/common.py)."""

    def invoke(self, ctx: click.Context):
        raw = [*getattr(ctx, "_protected_args", []), *ctx.args]  # invoke() empties them
        try:
            return super().invoke(ctx)
        except click.UsageError as exc:
            if "--json" not in raw:
                raise
            from rockblast.cli.common import EXIT_INPUT, error_object
            from rockblast.errors import InputError
            from rockblast.io.runfolder import dumps

            param = getattr(exc, "param", None)
            if param is not None:
                field = (
                    param.opts[0]
                    if param.param_type_name == "option"
                    else param.human_readable_name
                )
            else:
                field = getattr(exc, "option_name", None) or "usage"
            click.echo(dumps(error_object([InputError(field, None, exc.format_message())])))
            ctx.exit(EXIT_INPUT)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="rockblast")
@click.option("-v", "--verbose", count=True, help="More messages on stderr (-vv: debugging).")
@click.option("-q", "--quiet", is_flag=True, help="Only errors on stderr; no progress bar.")
@click.pass_context
def cli(ctx: click.Context, verbose: int, quiet: bool) -> None:
    """rockblast: simulate rock blasting from a blast design."""
    from rockblast.cli.runlog import verbosity

    if quiet and verbose:
        raise click.UsageError("-q and -v say opposite things")
    level = -1 if quiet else verbose
    ctx.obj = {"verbosity": level}
    ctx.with_resource(verbosity(level))


def _register_all() -> None:
    for name in COMMAND_MODULES:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:  # a family not written yet
                continue
            raise
        mod.register(cli)


_register_all()


def main() -> None:
    cli()


if __name__ == "__main__":  # pragma: no cover
    main()
