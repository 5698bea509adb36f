"""The README's examples, run as written: every fenced code block, in order, like a user following it.

Blocks by language:
- `sh`: each command line runs in bash (a trailing backslash continues it), in a scratch folder that
  links the repository's files and folders (so `fmus/`, `docs/`, `benchmarks/` resolve, and `out/`,
  `*.ssp` land in the scratch folder). `python -m pip install ...` is taken as done (the test runs in
  the installed environment) and `python -m pytest` is not run from inside the tests.
- `python`: the block is a script, run with the interpreter of the tests in the same folder.
- `toml`: a system description, written to a file and run for at most `QUICK_STOP` seconds.
- `output`: what the block before it prints; its numbers must agree with the printed ones within
  the block's `atol=`/`rtol=` (e.g. ```` ```output atol=1e-12 ````), in number and in value.
- `text`: a synopsis or a message shown as is, not run.

Shortened unless README_FULL=1 (the switch the README's "Tests" section documents): a `run` longer
than `QUICK_STOP` s gets `--stop-time QUICK_STOP`, a `campaign` at most `QUICK_RUNS` runs, and the
benchmark scripts their small sizes (`QUICK_OPTIONS`). With README_FULL=1 everything runs as written
(about 10 minutes) and the numbers the README states from those runs are compared too.
"""
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
FULL = os.environ.get("README_FULL") == "1"
QUICK_STOP, QUICK_RUNS = 10.0, 4
QUICK_OPTIONS = {"benchmarks/plant.py": ["--steps", "50"], "benchmarks/plant3d.py": ["--steps", "20"],
                 "benchmarks/fmi_layer.py": ["--steps", "100", "--repeat", "1"],
                 "benchmarks/master.py": ["--steps", "500", "--repeat", "1"],
                 "benchmarks/master_tracking.py": ["--stop-time", "0.2", "--repeat", "1"],
                 "benchmarks/tracking.py": ["--stop-time", "0.5", "--repeat", "1"],
                 "benchmarks/tracking3d.py": ["--stop-time", "0.5", "--repeat", "1"],
                 "benchmarks/campaign.py": ["--runs", "4", "--stop-time", "0.5"],
                 "benchmarks/speed.py": ["--repeat", "1", "--capture-cases", "1"],
                 "benchmarks/report.py": ["--quick"]}
LANGUAGES = ("sh", "python", "toml", "output", "text")
FENCE = re.compile(r"^( *)```(\S*)(.*)$")


def blocks(text):
    """[(line number, language, options, code)] of every fenced block; indentation of list items removed."""
    found, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        match = FENCE.match(lines[i])
        if not match:
            i += 1
            continue
        indent, language, options = len(match.group(1)), match.group(2), match.group(3).strip()
        start, body = i + 1, []
        i += 1
        while i < len(lines) and not lines[i].strip().startswith("```"):
            body.append(lines[i][indent:] if lines[i][:indent].strip() == "" else lines[i])
            i += 1
        found.append((start, language, options, "\n".join(body) + "\n"))
        i += 1
    return found


def test_every_code_block_is_fenced_with_a_known_language():
    """An indented command or an unlabelled fence would escape this test: the README must not have one."""
    text = README.read_text()
    outside = re.sub(r"^ *```.*?^ *```", "", text, flags=re.S | re.M)
    stray = [line for line in outside.splitlines() if re.match(r"^ {4,}(python|\$ |bash |cd |pip )", line)]
    assert not stray, f"indented code (use a fenced ```sh block): {stray}"
    unknown = [(n, lang) for n, lang, _, _ in blocks(text) if lang not in LANGUAGES]
    assert not unknown, f"code blocks without one of the languages {LANGUAGES}: {unknown}"


def test_no_link_leaves_the_repository():
    """Every link of the README points to a file of the repository; no path climbs out of it."""
    text = README.read_text()
    links = re.findall(r"\]\(([^)]+)\)", text)
    anchors = {_slug(h) for h in re.findall(r"^#+ (.*)$", text, flags=re.M)}
    files = [link for link in links if not link.startswith("#")]
    assert files and all(not re.match(r"[a-z]+:", link) and (ROOT / link).exists() for link in files), files
    assert all(link[1:] in anchors for link in links if link.startswith("#")), links
    assert not re.search(r"(?<!\.)\.\./", text) and "shared/" not in text    # ".../resources" is an ellipsis


def _slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def commands(code):
    """Command lines of an sh block: continuations joined, comments and blank lines dropped."""
    joined = re.sub(r"\\\n\s*", " ", code)
    return [line for line in (_strip_comment(raw) for raw in joined.splitlines()) if line]


def _strip_comment(line):
    """`line` up to a `#` that starts a shell comment (outside quotes, at a word's start)."""
    quote = None
    for i, char in enumerate(line):
        if quote:
            quote = None if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i].strip()
    return line.strip()


def shorten(command):
    """The quick version of one command (module docstring); unchanged with README_FULL=1."""
    if FULL:
        return command
    parts = [shorten_one(part.strip()) for part in command.split("&&")]
    return " && ".join(p for p in parts if p)


def shorten_one(command):
    words = shlex.split(command)
    if set(words) & {"|", ";", ">", "<", "||"}:
        return command      # a pipeline: left as it is
    if words[:4] == ["python", "-m", "pip", "install"] or words[:3] == ["python", "-m", "pytest"]:
        return ""      # installed already; the suite is not run from inside itself
    if words[:3] == ["python", "-m", "system"] and words[3:4] == ["run"]:
        words = _cap(words, "--stop-time", QUICK_STOP, always=True)
    elif words[:3] == ["python", "-m", "system"] and words[3:4] == ["campaign"]:
        words = _cap(words, "--runs", QUICK_RUNS)
    elif words[:1] == ["python"] and len(words) > 1 and words[1] in QUICK_OPTIONS:
        words = words[:2] + QUICK_OPTIONS[words[1]] + words[2:]
    return shlex.join(words)


def _cap(words, option, limit, always=False):
    if option in words:
        i = words.index(option) + 1
        words[i] = str(min(float(words[i]), limit)) if option == "--stop-time" else str(min(int(words[i]), limit))
        return words
    return words + [option, str(limit)] if always else words


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    """A folder that links every top-level entry of the repository but out/ (the user's current folder)."""
    folder = tmp_path_factory.mktemp("readme")
    for entry in ROOT.iterdir():
        if entry.name not in ("out", ".git") and not entry.name.endswith(".ssp"):
            (folder / entry.name).symlink_to(entry)
    return folder


def execute(language, code, folder, number):
    """Run one block; return what it printed. Fails the test with the block's line on a non-zero exit."""
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONUNBUFFERED": "1",   # `python` is the tests' interpreter
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    if language == "sh":
        printed = []
        for command in commands(code):
            quick = shorten(command)
            if not quick:
                continue
            done = subprocess.run(["bash", "-c", quick], cwd=folder, capture_output=True, text=True, timeout=1800,
                                  env=env)
            assert done.returncode == 0, f"README line {number}: {quick}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
            printed.append(done.stdout)
        return "".join(printed)
    if language == "toml":
        path = folder / f"readme_block_{number}.toml"
        path.write_text(code)
        return execute("sh", f"python -m system run {path.name} --out out/readme-{number}", folder, number)
    script = folder / f"readme_block_{number}.py"
    script.write_text(code)
    done = subprocess.run([sys.executable, script.name], cwd=folder, capture_output=True, text=True, timeout=1800,
                          env=env)
    assert done.returncode == 0, f"README line {number}:\n{code}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout + done.stderr


NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def compare_output(expected, printed, options, number):
    """The numbers of an ```output block against the printed ones, within its tolerances."""
    tolerances = dict(option.split("=") for option in options.split())
    atol, rtol = float(tolerances.get("atol", 0)), float(tolerances.get("rtol", 0))
    want, got = [float(x) for x in NUMBER.findall(expected)], [float(x) for x in NUMBER.findall(printed)]
    assert len(want) == len(got), f"README line {number}: expected {expected!r}, the block printed {printed!r}"
    for a, b in zip(want, got):
        assert abs(a - b) <= atol + rtol * abs(a), f"README line {number}: {a} stated, {b} printed ({options})"


def test_every_block_runs_as_written_and_prints_what_the_readme_says(workspace):
    found = blocks(README.read_text())
    assert len(found) >= 10
    printed = {}
    previous = None
    for number, language, options, code in found:
        if language == "output":
            assert previous is not None, f"README line {number}: an output block must follow a code block"
            compare_output(code, printed[previous], options, number)
        elif language != "text":
            printed[number] = execute(language, code, workspace, number)
            previous = number
    check_stated_numbers(workspace)
    check_benchmark_table(found, printed)


def _table_rows(text, first_cell):
    """The cells of the markdown table rows of `text` that start with `first_cell`."""
    return [[c.strip() for c in line.strip().strip("|").split("|")] for line in text.splitlines()
            if line.strip().startswith(f"| {first_cell}")]


def check_stated_numbers(workspace):
    """Numbers the README states that the blocks' runs reproduce (see each comparison's tolerance)."""
    import json
    text = README.read_text()
    summary = json.loads((workspace / "out" / "tracking" / "summary.json").read_text())
    row = _table_rows(text, "10 ms")[0]        # the tracking table, printed to 3 significant digits
    metrics = summary["metrics"]
    assert abs(metrics["object_error_vs_analysis_percent_e0"] - float(row[1])) <= 0.005
    assert abs(metrics["internal_force_vs_analysis_percent_F_I0"] - float(row[2])) <= 0.05
    robustness = subprocess.run([sys.executable, "docs/robustness.py", "out/robustness/campaign.csv"],
                                cwd=workspace, capture_output=True, text=True, timeout=300)
    assert robustness.returncode == 0, robustness.stderr
    stated, made = _robustness_rows(text), _robustness_rows(robustness.stdout)
    assert [r[0] for r in made] == [r[0] for r in stated]       # the table the README shows is the script's
    assert [r[1] for r in made] == [r[1] for r in stated]       # its nominal column: a deterministic run
    if FULL:
        assert made == stated and _robustness_header(robustness.stdout) == _robustness_header(text)


ROBUSTNESS = "### Robustness of the tracking controller"   # the README's section of docs/robustness.py's table


def _robustness_table(text):
    """The text from the robustness table's header on (in the README: the one of its section)."""
    start = text.index(ROBUSTNESS) if ROBUSTNESS in text else 0
    return text[text.index("| at t = 5 s", start):]


def _robustness_header(text):
    return _robustness_table(text).splitlines()[0]


def _robustness_rows(text):
    """The body rows of the robustness table (the lines after its header, up to the first that is not a row)."""
    rows = []
    for line in _robustness_table(text).splitlines()[2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows


def check_benchmark_table(found, printed):
    """The README's benchmark table has the rows (script, what) that benchmarks/report.py prints."""
    report = [n for n, language, _, code in found if language == "sh" and "benchmarks/report.py" in code]
    assert report, "the README shows no `python benchmarks/report.py`"
    rows = lambda text: [cells[:2] for cells in _table_rows(text, "`benchmarks/")]  # noqa: E731
    assert rows(printed[report[0]]) == rows(README.read_text())
    assert "Measured " in README.read_text() and " cores, Python " in README.read_text()
