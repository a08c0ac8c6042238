"""What README.md and docs/*.md name must exist today, and they speak of today only.

Each test reads the pages and asks the thing named, never a list kept beside it:
- the code map of docs/development.md names every module of src/bouncing_bead, and only those
  (the file system);
- every config key named in code is a key of the schemas (workflow/schemas/, read by
  tools/config_reference.py), and a page that lists the top-level keys lists them all;
- every ``bouncing_bead.x.y.Z`` path (and ``bb.Z``, ``sim.x.Z`` ...) resolves (the import system);
- every ``bouncing-bead SUB --opt`` is an option of that subcommand of ``cli.build_parser()``,
  and every ``tools/X.py --opt`` and ``benchmarks/X.py --opt`` exists and its own argparse
  parser takes the option;
- every conda environment of workflow/envs/ is named in a page, with ``--sdm conda``;
- no page cites a source line number;
- no page names a commit, a date, a past release or a "before -> after" (that is CHANGELOG.md's).
Every checker is tested on a page with known faults, so that it can fail.
"""

import argparse
import importlib
import importlib.util
import re
import runpy
import sys

import pytest
import yaml

from tests.support import ROOT
from tests.test_docs import CODE_SPAN, prose_lines

SRC = ROOT / "src" / "bouncing_bead"


def pages(root=ROOT):
    """The pages a user reads: the README and docs/*.md (CHANGELOG.md is history by design)."""
    return [root / "README.md", *sorted((root / "docs").glob("*.md"))]


def page_id(path):
    return path.relative_to(ROOT).as_posix()


def code_of(text):
    """(line number, code) for every line of a fenced or indented code block and every code
    span of a Markdown text."""
    found = []
    for number, blanked, raw in prose_lines(text):
        if not blanked and raw.strip():
            if not re.match(r"^ {0,3}(```|~~~)", raw):
                found.append((number, raw))
        else:
            found.extend((number, m.group(2)) for m in CODE_SPAN.finditer(raw))
    return found


# --- the code map ------------------------------------------------------------------------

def code_map_block(text):
    """The lines of the fenced block under the heading 'Code map'."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if re.match(r"^#+\s+Code map\s*$", line))
    open_ = next(i for i in range(start, len(lines)) if lines[i].startswith("```"))
    close = next(i for i in range(open_ + 1, len(lines)) if lines[i].startswith("```"))
    return lines[open_ + 1:close]


MODULE = re.compile(r"(?<![\w./])((?:[a-z_]\w*/)*[a-z_]\w*\.py)\b")


def code_map_modules(text):
    """The modules of src/bouncing_bead/ that the code map names, as paths relative to it. The
    tree starts at its line ``src/bouncing_bead/`` and ends at the next line without indent; a
    line whose first word is ``pkg/`` opens that subpackage (and names its __init__.py), one
    whose first word is a module of the top level returns to it. A bare ``name.py`` belongs to
    the open package, a ``pkg/name.py`` is relative to src/bouncing_bead."""
    lines = code_map_block(text)
    start = next(i for i, line in enumerate(lines) if line.strip() == "src/bouncing_bead/")
    named, package = set(), ""
    for line in lines[start + 1:]:
        if line and not line[0].isspace():
            break
        first = re.match(r"^  (\S+)", line)
        if first and first.group(1).endswith("/"):
            package = first.group(1)
            line = line.replace(package, "", 1)
            named.add(package + "__init__.py")  # the package itself
        elif first:  # a module of the top level (the line is not a continuation)
            package = ""
        for name in MODULE.findall(line):
            named.add(name if "/" in name else package + name)
    return named


def package_modules(src=SRC):
    return {p.relative_to(src).as_posix() for p in src.rglob("*.py")
            if "__pycache__" not in p.parts}


# --- config keys -------------------------------------------------------------------------

def _load_tool(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def schema_keys(root=ROOT):
    """Every key path of both schemas (``sweeps.free.n_seeds``, ``sensitivity.name``), as
    tools/config_reference.py walks them for config/README.md; list items' ``[]`` dropped."""
    reference = _load_tool("config_reference")
    config = yaml.safe_load((root / "workflow/schemas/config.schema.yaml").read_text())
    experiment = yaml.safe_load((root / "workflow/schemas/experiment.schema.yaml").read_text())
    rows = (reference.rows(config, config)
            + reference.rows(experiment, experiment, "experiment."))
    return {key.replace("[]", "") for key, *_ in rows}


def top_level_keys(root=ROOT):
    config = yaml.safe_load((root / "workflow/schemas/config.schema.yaml").read_text())
    return set(config["properties"])


FILE_SUFFIX = re.compile(
    r"\.(py|smk|ya?ml|json|csv|parquet|html|md|png|pdf|svg|tsv|rst|txt|log|toml|cff|npz|lock)$")
DOTTED = re.compile(r"(?<![\w./$-])([A-Za-z_]\w*(?:\[\d*\])?(?:\.[A-Za-z_]\w*(?:\[\d*\])?)+)"
                    r"(?![\w/-])")
PACKAGE_PARTS = {p.stem if p.is_file() else p.name for p in SRC.iterdir()
                 if (p.suffix == ".py" or (p / "__init__.py").exists())
                 and not p.name.startswith("_")}


def dotted_names(code):
    """Dotted names in a piece of code (``fit.gamma_range``, ``bouncing_bead.io.read_metadata``),
    file names (``config.yaml``) and parts of paths left out."""
    for match in DOTTED.finditer(code):
        name = match.group(1)
        end = match.end(1)
        if FILE_SUFFIX.search(name) or code[end:end + 1] == "/":
            continue
        # a name followed by .ext is a file name cut by the regex (``runs_free.parquet``)
        if re.match(r"\.[A-Za-z]", code[end:end + 2]):
            continue
        yield name


def resolves(path):
    """Whether ``path`` (``bouncing_bead.sim.api.simulate``) names a module or an attribute."""
    parts = path.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for part in parts[cut:]:
            if not hasattr(obj, part):
                return False
            obj = getattr(obj, part)
        return True
    return False


def reference_problems(text, keys, top):
    """Dotted names in the code of a page that resolve neither as a config key of the schemas
    nor as a name of the package: ``bouncing_bead.X`` and ``bb.X`` must import; a name whose
    first part is a top-level config key must be a key (or, where that part is also a
    subpackage, as ``experiment``, a name of the package); one whose first part is a module of
    the package (``sim.checks.check_model``) must import."""
    problems = []
    for number, code in code_of(text):
        for name in dotted_names(code):
            first = name.split(".")[0]
            bare = re.sub(r"\[\d*\]", "", name)
            if first in ("bouncing_bead", "bb"):
                python = "bouncing_bead" + bare[len(first):]
                if not resolves(python):
                    problems.append(f"{number}: {name} does not import ({python})")
            elif first in top:
                if bare not in keys and not (first in PACKAGE_PARTS
                                             and resolves("bouncing_bead." + bare)):
                    problems.append(f"{number}: {name} is not a key of the config schemas")
            elif first in PACKAGE_PARTS:
                if not resolves("bouncing_bead." + bare):
                    problems.append(f"{number}: {name} is not a name of bouncing_bead")
    return problems


def listed_top_level_keys(text):
    """Lists of top-level keys a page gives: the ``allowed here:`` line of the workflow's
    message for an unknown top-level key, and any line that says it lists them."""
    found = []
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if "unknown key(s)" in line and i + 1 < len(lines) and "allowed here:" in lines[i + 1]:
            listed = lines[i + 1].split("allowed here:", 1)[1]
            found.append((i + 2, {k.strip(" `.") for k in listed.split(",") if k.strip()}))
    return found


# --- commands ----------------------------------------------------------------------------

COMMAND_END = re.compile(r"\s(#|\|\||\||;|&&|>)\s|`")
OPTION = re.compile(r"(?<![\w-])(--[A-Za-z][\w-]*)")


def option_strings(parser):
    return {s for action in parser._actions for s in action.option_strings}


def cli_subcommands():
    """The subcommands of ``bouncing-bead`` and their parsers, from the parser the command
    itself builds."""
    from bouncing_bead import cli

    parser = cli.build_parser()
    subs = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            subs.update(action.choices)
    return parser, subs


class _Captured(Exception):
    def __init__(self, parser):
        self.parser = parser


def script_parser(path):
    """The argparse parser a script builds in its main(): the script is loaded under another
    name than __main__, and its main() is stopped at parse_args()."""
    def capture(self, args=None, namespace=None):
        raise _Captured(self)

    saved = argparse.ArgumentParser.parse_args, sys.argv
    argparse.ArgumentParser.parse_args = capture
    sys.argv = [str(path)]
    sys.path.insert(0, str(path.parent))
    try:
        namespace = runpy.run_path(str(path), run_name="docs_check")
        if "main" not in namespace:
            raise AssertionError(f"{path}: no main() to ask for its options")
        try:
            namespace["main"]()
        except TypeError:
            namespace["main"]([])
    except _Captured as captured:
        return captured.parser
    finally:
        argparse.ArgumentParser.parse_args, sys.argv = saved
        sys.path.remove(str(path.parent))
    raise AssertionError(f"{path}: main() built no argparse parser")


def commands(text):
    """(line, program, subcommand or None, options) of every documented call of
    ``bouncing-bead`` (or ``python -m bouncing_bead``) and of a script under tools/ or
    benchmarks/, in the code of a page."""
    found = []
    for number, code in code_of(text):
        for match in re.finditer(r"(?<![\w/-])(bouncing-bead|-m bouncing_bead)(?![\w.:-])", code):
            rest = code[match.end():]
            rest = rest[:m.start()] if (m := COMMAND_END.search(rest)) else rest
            words = rest.split()
            sub = words[0] if words and not words[0].startswith(("-", "<")) else None
            if words and words[0].startswith("<"):  # bouncing-bead <command> --help
                continue
            found.append((number, "bouncing-bead", sub, OPTION.findall(rest)))
        for match in re.finditer(r"(?<![\w/.-])((?:tools|benchmarks)/[\w-]+\.py)\b", code):
            rest = code[match.end():]
            rest = rest[:m.start()] if (m := COMMAND_END.search(rest)) else rest
            found.append((number, match.group(1), None, OPTION.findall(rest)))
    return found


def command_problems(text, root=ROOT):
    parser, subs = cli_subcommands()
    problems, parsers = [], {}
    for number, program, sub, options in commands(text):
        if program == "bouncing-bead":
            if sub is not None and sub not in subs:
                problems.append(f"{number}: bouncing-bead has no subcommand {sub!r} "
                                f"(it has {sorted(subs)})")
                continue
            accepted = option_strings(subs[sub] if sub else parser)
            where = f"bouncing-bead {sub}" if sub else "bouncing-bead"
        else:
            path = root / program
            if not path.is_file():
                problems.append(f"{number}: {program}: no such script")
                continue
            if not options:
                continue
            if path not in parsers:
                parsers[path] = option_strings(script_parser(path))
            accepted, where = parsers[path], program
        for option in options:
            if option not in accepted:
                problems.append(f"{number}: {where} has no option {option}")
    return problems


# --- line numbers, history ---------------------------------------------------------------

SOURCE_FILE = r"(?:[\w./-]*\.(?:py|smk)|Snakefile|[\w./-]*schema\.ya?ml)"
LINE_NUMBER = [
    re.compile(SOURCE_FILE + r":\d+"),                              # common.smk:32
    re.compile(SOURCE_FILE + r"\W{0,3}(?:,|\s)\s*(?:at\s+|on\s+)?lines?\s+\d+", re.I),
    re.compile(r"\blines?\s+\d+(?:\s*(?:-|–|,|and)\s*\d+)*\s+of\s+(?:the\s+)?`?" + SOURCE_FILE,
               re.I),                                               # line 66 of the Snakefile
    re.compile(r"\((?:the\s+)?Snakefile'?s?\s+line\s+\d+\)|Snakefile\s*\(line\s+\d+\)", re.I),
]


def line_number_citations(text):
    """Places where a page cites a line of a source file of the project (anywhere in the
    text, code included: a quoted message that names one goes stale as well)."""
    return [f"{number}: {m.group(0)}" for number, line in enumerate(text.splitlines(), 1)
            for pattern in LINE_NUMBER for m in pattern.finditer(line)]


HEX = re.compile(r"(?<![\w.-])(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}(?![\w-])")
ISO_DATE = re.compile(r"(?<!\d)(?:19|20)\d\d-(?:0[1-9]|1[0-2])-(?:0[1-9]|[12]\d|3[01])(?!\d)")
NUMBER = r"[-+−]?\d[\d.,]*(?:\s*%)?"
ARROW = re.compile(rf"{NUMBER}\s*(?:->|→|=>)\s*{NUMBER}")


def released_versions(root=ROOT):
    """The releases CHANGELOG.md has entries for, and the current one (pyproject.toml's)."""
    changelog = (root / "CHANGELOG.md").read_text(encoding="utf-8")
    released = set(re.findall(r"^## \[(\d+\.\d+\.\d+)\]", changelog, re.M))
    current = re.search(r'^version\s*=\s*"([^"]+)"', (root / "pyproject.toml").read_text(),
                        re.M).group(1)
    return released, current


def history_problems(text, root=ROOT):
    """A commit (hex of 7-40 digits, not a config hash), an ISO date, a past release of the
    project or a "before -> after" between numbers, outside fenced and indented code blocks
    (code spans included)."""
    released, current = released_versions(root)
    past = released - {current}
    problems = []
    for number, blanked, raw in prose_lines(text):
        if not blanked and raw.strip():
            continue  # a code block: quoted output, not what the page says
        for m in HEX.finditer(raw):
            if "hash" not in raw[max(0, m.start() - 30):m.start()].lower():
                problems.append(f"{number}: commit {m.group(0)}")
        problems += [f"{number}: date {m.group(0)}" for m in ISO_DATE.finditer(raw)]
        problems += [f"{number}: before -> after {m.group(0)!r}" for m in ARROW.finditer(raw)]
        for m in re.finditer(r"(?<![\w.])(\d+\.\d+\.\d+)(?![\w.]*\d)", raw):
            if m.group(1) in past:
                problems.append(f"{number}: past release {m.group(1)}")
    return problems


# --- the tests ---------------------------------------------------------------------------

def test_the_code_map_names_every_module_of_the_package_and_only_those():
    named = code_map_modules((ROOT / "docs/development.md").read_text(encoding="utf-8"))
    actual = package_modules()
    assert sorted(actual - named) == [], "modules of src/bouncing_bead the code map leaves out"
    assert sorted(named - actual) == [], "the code map names modules that do not exist"


@pytest.mark.parametrize("page", pages(), ids=page_id)
def test_every_config_key_and_package_name_in_code_exists(page):
    assert reference_problems(page.read_text(encoding="utf-8"), schema_keys(),
                              top_level_keys()) == []


@pytest.mark.parametrize("page", pages(), ids=page_id)
def test_a_list_of_the_top_level_keys_lists_them_all(page):
    top = top_level_keys()
    for number, listed in listed_top_level_keys(page.read_text(encoding="utf-8")):
        assert sorted(top - listed) == [] and sorted(listed - top) == [], f"line {number}"


def test_the_top_level_keys_are_listed_somewhere():
    """The troubleshooting page quotes the message with every top-level key."""
    text = (ROOT / "docs/troubleshooting.md").read_text(encoding="utf-8")
    assert listed_top_level_keys(text)


@pytest.mark.parametrize("page", pages(), ids=page_id)
def test_every_documented_command_and_option_exists(page):
    assert command_problems(page.read_text(encoding="utf-8")) == []


@pytest.mark.parametrize("page", pages(), ids=page_id)
def test_no_page_cites_a_source_line_number(page):
    assert line_number_citations(page.read_text(encoding="utf-8")) == []


@pytest.mark.parametrize("page", pages(), ids=page_id)
def test_no_page_names_a_commit_a_date_a_past_release_or_a_before_and_after(page):
    assert history_problems(page.read_text(encoding="utf-8")) == []


def test_every_conda_environment_of_the_workflow_is_documented_with_its_flag():
    envs = sorted((ROOT / "workflow/envs").glob("*.yaml"))
    assert envs, "workflow/envs/ has no environment"
    text = "\n".join(p.read_text(encoding="utf-8") for p in pages())
    assert "--sdm conda" in text
    assert [e.name for e in envs if f"workflow/envs/{e.name}" not in text] == []


# The checkers on pages with known faults: each must find every fault, and only those.

def test_the_code_map_checker_reads_packages_and_continuations():
    text = ("## Code map\n\n```\nsrc/bouncing_bead/\n"
            "  __init__.py  cli.py   the API; the command line\n"
            "  sim/       loop.py     the loop; flight.py too\n"
            "             api.py  orbits.py   more, and see sim/other.py\n"
            "                         a continuation naming rng.py\n"
            "  analysis/  fit.py      fits\n"
            "  report.py              the page\n"
            "Snakefile                rules; workflow/scripts/run.py\n```\n")
    assert code_map_modules(text) == {
        "__init__.py", "cli.py", "sim/__init__.py", "analysis/__init__.py", "sim/loop.py",
        "sim/flight.py", "sim/api.py", "sim/orbits.py", "sim/other.py", "sim/rng.py",
        "analysis/fit.py", "report.py"}


def test_the_reference_checker_finds_stale_keys_and_paths():
    keys = {"simulation", "simulation.cutoff", "sweeps", "sweeps.free", "experiment",
            "experiment.detect", "experiment.recordings", "experiment.recordings.file"}
    top = {"simulation", "sweeps", "experiment"}
    text = ("Set `simulation.cutoff` and `sweeps.free.n_seeds: 4`; see `config.yaml`,\n"
            "`results/sims/free.parquet`, `experiment.recordings[0].file`, `experiment.score`\n"
            "and `experiment.nothing`, `bouncing_bead.io.read_metadata(path)`,\n"
            "`bouncing_bead.simulate.SimulationBudgetError`, `bb.simulate`, `sim.nope.f`,\n"
            "`sim.checks.check_model`, `r.mean_H`.\n\n"
            "```\nbouncing_bead.no_such_module.X: message\n```\n")
    assert reference_problems(text, keys, top) == [
        "1: sweeps.free.n_seeds is not a key of the config schemas",
        "3: experiment.nothing is not a key of the config schemas",
        "4: bouncing_bead.simulate.SimulationBudgetError does not import "
        "(bouncing_bead.simulate.SimulationBudgetError)",
        "4: sim.nope.f is not a name of bouncing_bead",
        "8: bouncing_bead.no_such_module.X does not import (bouncing_bead.no_such_module.X)"]


def test_the_list_checker_reads_the_allowed_keys():
    text = "```\n  unknown key(s): sweep\n  allowed here: claims, fit, seed\n```\n"
    assert listed_top_level_keys(text) == [(3, {"claims", "fit", "seed"})]


def test_the_command_checker_asks_the_parsers(tmp_path):
    (tmp_path / "tools").mkdir()
    (tmp_path / "tools/t.py").write_text(
        "import argparse\n\ndef main():\n    ap = argparse.ArgumentParser()\n"
        "    ap.add_argument('--good')\n    ap.parse_args()\n    raise SystemExit('ran')\n")
    text = ("```bash\nuv run bouncing-bead simulate --gamma 2 --eps 0.88 --no-such-option 1\n"
            "uv run bouncing-bead simulat --gamma 2\n"
            "uv run bouncing-bead analyse rec.csv --nu 60 --gamma 1 --events out.csv  # --x\n"
            "uv run python tools/t.py --good 1 --bad 2\nuv run python tools/gone.py --x\n```\n"
            "Or `bouncing-bead check-config --json` and `bouncing-bead <command> --help`.\n"
            "```\nbouncing-bead: error: config file my.yaml, line 4: --not-an-option\n```\n")
    assert [p.split(" (it has")[0] for p in command_problems(text, tmp_path)] == [
        "2: bouncing-bead simulate has no option --no-such-option",
        "3: bouncing-bead has no subcommand 'simulat'",
        "5: tools/t.py has no option --bad",
        "6: tools/gone.py: no such script",
        "8: bouncing-bead check-config has no option --json"]


def test_the_line_number_checker_finds_citations():
    text = ("WorkflowError in file \".../workflow/rules/common.smk\", line 32:\n"
            "the raise at `common.smk:224`, and pipeline.py line 12;\n"
            "line 66 of the Snakefile; the Snakefile (line 66)\n"
            "config file config/my.yaml, line 4, column 9: a user's file, not the project's\n"
            "a table of 12 lines\n")
    assert [p.split(":")[0] for p in line_number_citations(text)] == ["1", "2", "2", "3", "3"]


def test_the_history_checker_finds_commits_dates_releases_and_arrows(tmp_path):
    (tmp_path / "CHANGELOG.md").write_text("## [0.2.0] - x\n## [0.1.0] - x\n")
    (tmp_path / "pyproject.toml").write_text('[project]\nversion = "0.2.0"\n')
    text = ("Made by commit dc2642f on 2026-12-20; config hash 5ec8f76d750f2a83.\n"
            "As in 0.1.0, the time went 5.7 -> 4.0 s (12 % → 9 %); this is 0.2.0.\n"
            "A deadbeef word, a number 1234567, a plugin 2.8.x, the map (θ, v) → (θ + T, v).\n\n"
            "```\nmoved to simulations.parquet.20261216T071502Z, commit abc1234\n```\n")
    assert history_problems(text, tmp_path) == [
        "1: commit dc2642f", "1: date 2026-12-20", "2: before -> after '5.7 -> 4.0'",
        "2: before -> after '12 % → 9 %'", "2: past release 0.1.0"]


@pytest.mark.parametrize("page", sorted((ROOT / "docs").glob("*.md")), ids=lambda p: p.name)
def test_every_page_links_the_symbols_box(page):
    # the README defines the symbols and units every page uses; each page points to it near
    # its top, where a reader who meets an unknown symbol looks first
    head = "\n".join(page.read_text(encoding="utf-8").splitlines()[:8])
    assert "../README.md#symbols-and-units" in head, f"{page.name}: no link to the symbols box"
