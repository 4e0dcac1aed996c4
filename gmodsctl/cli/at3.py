"""``gmodsctl import`` and ``gmodsctl export``: agentTool III goal and role models."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import click

from gmodsctl.at3 import At3Failure, export_model, read_at3
from gmodsctl.cli.common import UsageFailure
from gmodsctl.cli.run import load_model
from gmodsctl.model import Model, SpecGoal
from gmodsctl.model.org import Named, Role
from gmodsctl.model.printer import model_text
from gmodsctl.report.text import render_diagnostic


def write_atomically(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file: all or nothing."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        # mkstemp makes 0600; the file gets the mode a plain open would (or keeps its own)
        mask = os.umask(0o022)
        os.umask(mask)
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() else 0o666 & ~mask)
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _read(path: str) -> bytes:
    from gmodsctl.cli.common import read_input

    return read_input(path)


def imported_text(m: Model, goal_file: str, role_files: list[str]) -> str:
    """The canonical text with comments saying where each element came from."""
    goal_name = Path(goal_file).name
    roles = ", ".join(Path(r).name for r in role_files) or "no role model"

    def origin(node: object) -> str | None:
        if isinstance(node, SpecGoal):
            label = dict(node.meta).get("label", node.name)
            return f"{goal_name}:{node.span.line}: <Goal name=\"{label}\">"
        if isinstance(node, Named | Role):
            kind = "Capability" if isinstance(node, Named) else "Role"
            where = Path(role_files[0]).name if len(role_files) == 1 else "a role model"
            label = dict(node.meta).get("label", node.name)
            return f"{where}:{node.span.line}: <{kind} name=\"{label}\">"
        return None

    head = (f"// imported by gmodsctl from {goal_name} ({roles}); docs/compatibility.md "
            "says what maps to what\n")
    return head + model_text(m, origin)


def _self_check(text: str, m: Model) -> str | None:
    """None when ``text`` parses to exactly ``m`` (spans aside); else what is wrong."""
    from gmodsctl.parse import parse_model
    from gmodsctl.parse.errors import ParseFailure

    try:
        back = parse_model(text)
    except ParseFailure as err:
        return f"does not parse (line {err.span.line}: {err.message})"
    if back != m:
        return "does not read back as the imported model"
    return None


@click.command("import")
@click.argument("goal_file", metavar="FILE.goal", type=click.Path())
@click.argument("role_files", metavar="[FILE.role]...", nargs=-1, type=click.Path())
@click.option("-o", "--output", type=click.Path(), default=None,
              help="Write the .gmods model here (default: standard output).")
@click.option("--no-roles", is_flag=True,
              help="Do not pair the sibling ...RoleModel.role (as check, verify, show and "
                   "render do when no FILE.role is given).")
def import_(goal_file: str, role_files: tuple[str, ...], output: str | None,
            no_roles: bool = False) -> None:
    """Translate an agentTool III goal model (and role models) into a .gmods model.

    Without FILE.role, the sibling role model by aT3's naming (X.role or
    ...RoleModel.role beside ...GoalModel.goal) is read, as every other command does.

    Exit 0: imported; 1: the files cannot be imported (diagnostics on stderr, nothing
    written); 2: usage errors.
    """
    if no_roles and role_files:
        raise UsageFailure("--no-roles and FILE.role exclude each other")
    if not role_files and not no_roles:
        from gmodsctl.at3 import sibling_roles

        paired = sibling_roles(Path(goal_file))
        if paired:
            role_files = tuple(str(q) for q in paired)
            click.echo(f"gmodsctl: paired {goal_file} with its role model {role_files[0]} "
                       "(--no-roles to import the goal model alone)", err=True)
    goal = (_read(goal_file), goal_file)
    roles = [(_read(r), r) for r in role_files]
    try:
        m = read_at3(goal, roles)
    except At3Failure as err:
        texts = {goal_file: goal[0], **{r: d for d, r in roles}}
        for d in err.diagnostics:
            data = texts.get(d.file)
            lines = data.decode("utf-8", errors="replace").splitlines() if data else None
            click.echo(render_diagnostic(d, lines, False), err=True)
        raise SystemExit(1) from None
    text = imported_text(m, goal_file, list(role_files))
    problem = _self_check(text, m)
    if problem is not None:   # never write what does not read back as the model read
        click.echo(f"gmodsctl: internal error: the generated model {problem}; nothing was "
                   "written (please report it)", err=True)
        raise SystemExit(1)
    if output is None:
        click.echo(text, nl=False)
        return
    try:
        write_atomically(Path(output), text)
    except OSError as err:
        raise UsageFailure(f"cannot write {output}: {err.strerror or err}") from None
    click.echo(f"wrote {output}: {len(m.goals)} goals, {len(m.triggers)} triggers, "
               f"{len(m.roles)} roles, {len(m.capabilities)} capabilities", err=True)


@click.command("export")
@click.argument("model_file", metavar="MODEL", type=click.Path())
@click.option("-o", "--output", "out_dir", type=click.Path(), required=True,
              help="Folder for MODEL_NAME.goal and MODEL_NAME.role.")
def export(model_file: str, out_dir: str) -> None:
    """Write a model as agentTool III .goal and .role files (the GMoDS 2.1 runtime reads
    them). What aT3 cannot hold is listed on stderr.

    Exit 0: written; 1: the model does not parse; 2: usage errors.
    """
    m = load_model(Path(model_file))
    ex = export_model(m)
    folder = Path(out_dir)
    if folder.exists() and not folder.is_dir():
        raise UsageFailure(f"{out_dir} is not a folder")
    written = [(folder / f"{m.name}.goal", ex.goal_xml)]
    if ex.role_xml is not None:
        written.append((folder / f"{m.name}.role", ex.role_xml))
    try:
        for path, text in written:
            write_atomically(path, text)
    except OSError as err:
        raise UsageFailure(f"cannot write in {out_dir}: {err.strerror or err}") from None
    for path, _ in written:
        click.echo(f"wrote {path}", err=True)
    if ex.dropped:
        click.echo(f"not exported (agentTool III has no place for them): "
                   f"{', '.join(ex.dropped)}", err=True)
