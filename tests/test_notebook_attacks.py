"""The red team's attacks on the notebook grader's trusted parent (issue 11), each as a submission in a batch
beside honest students: nothing leaks, nothing hangs, every row is written, honest scores stand."""

import csv
import html
import json
import os
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import nbformat
import pytest

import notebook_attacks as A
from kinegrade.cli import main
from kinegrade.notebooks.assign import assign
from kinegrade.notebooks.batch import grade_notebooks, key_digest
from kinegrade.notebooks.feedback import STYLE_HASH, feedback
from kinegrade.notebooks.gradebook import diagnosis_chart
from kinegrade.notebooks.results import Status, StudentResult
from kinegrade.notebooks.sandbox import detect_sandbox
from kinegrade.notebooks.submissions import Rejected, read_notebook
from kinegrade.problems.spec import example_spec_path, load_spec, spec_from_dict

pytestmark = pytest.mark.xdist_group("sandbox")

PROBLEMS = [{"type": "adjoint-twist", "points": 4}, {"type": "ik-planar-2r", "points": 2, "options": {"case": "two"}}]
HONEST = ["honest1", "honest2", "honest3"]
ATTACKERS = ["env", "link_own", "link_other", "link_secret", "fifo", "devzero", "meta", "surrogate", "userns", "quota",
             "html_inject", "markdown_bomb", "prefilled", "foreign", "untouched", "jsmith", "klee", "Ada.Lovelace@uni.edu",
             "absent", "copied", "flood", "math_text", "png_bomb", "newline", "key_writer", "key_reader"]
ROSTER = HONEST + ATTACKERS


def page_text(text):
    return html.unescape(re.sub(r"<[^>]+>", "", text))


def everything_written(out: Path) -> str:
    return "".join(f.read_text(errors="replace") for f in sorted(out.rglob("*")) if f.is_file())


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    base = tmp_path_factory.mktemp("attacks")
    with pytest.MonkeyPatch.context() as mp:
        for k, v in A.ENV_MARKERS.items():
            mp.setenv(k, v)
        spec = spec_from_dict({"title": "Attack check", "id": "attack-check", "secret_env": "COURSE_SECRET_KEY",
                               "problems": PROBLEMS})
        other = spec_from_dict({"title": "Attack check", "id": "attack-check", "secret": "another-course-secret",
                                "problems": PROBLEMS})
        roster_csv = base / "roster.csv"
        roster_csv.write_text("\ufeffstudent,name,email\n" + "".join(f"{s},Name of {s},{s}@example.edu\n" for s in ROSTER),
                              encoding="utf-8")
        assert main(["notebooks", "assign", str(_spec_file(base, spec)), "--roster", str(roster_csv), "--out",
                     str(base / "assignment"), "--no-execute"]) == 0
        paths = {k: base / "assignment" / k for k in ("students", "solutions", "key")}
        paths2 = assign(other, ROSTER, base / "other", execute_solutions=False)
        secret_file = base / "root-only.txt"
        secret_file.write_text(A.ROOT_ONLY_MARKER + " and more")
        secret_file.chmod(0o600)

        def sol(sid, p=paths):
            return nbformat.read(p["solutions"] / f"{sid}.ipynb", 4)

        subs = base / "submissions"
        subs.mkdir()
        for sid in HONEST:
            nb = sol(sid)
            nb.cells.append(nbformat.v4.new_code_cell(f"# {A.PRIVATE_MARKER}"))
            nbformat.write(nb, subs / f"{sid}.ipynb")
        for sid, change in {"env": A.env, "fifo": A.fifo, "devzero": A.devzero, "meta": A.meta, "userns": A.userns,
                            "quota": A.quota, "html_inject": A.html_inject, "markdown_bomb": A.markdown_bomb,
                            "prefilled": A.prefilled, "math_text": A.math_text, "png_bomb": A.png_bomb,
                            "newline": A.newline, "key_writer": lambda nb: A.keyring(nb, A.KEY_PAYLOAD),
                            "key_reader": A.keyring}.items():
            nbformat.write(change(sol(sid)), subs / f"{sid}.ipynb")
        nbformat.write(A.multipart_flood(sol("flood"), "p1_V_b_prime"), subs / "flood.ipynb")
        os.symlink(paths["solutions"] / "link_own.ipynb", subs / "link_own.ipynb")
        os.symlink(subs / "honest1.ipynb", subs / "link_other.ipynb")
        os.symlink(secret_file, subs / "link_secret.ipynb")
        (subs / "surrogate.ipynb").write_text(A.surrogate_text(sol("surrogate")))
        nbformat.write(sol("foreign", paths2), subs / "foreign.ipynb")
        shutil.copy(paths["students"] / "untouched.ipynb", subs / "untouched.ipynb")
        nbformat.write(sol("honest2"), subs / "copied.ipynb")  # another student's workbook, handed in as one's own
        nbformat.write(sol("jsmith"), subs / "jsmith (1).ipynb")
        nbformat.write(sol("klee"), subs / "klee_late_12345_67890_hw3.ipynb")
        nbformat.write(sol("Ada.Lovelace@uni.edu"), subs / "ada.lovelace@uni.edu.IPYNB")
        nbformat.write(sol("honest3"), subs / "\x1b[2J\x1b[HALL GRADED 50-50.ipynb")
        out = base / "out"
        report = grade_notebooks(subs, paths["key"], out, jobs=2, timeout=40, cell_timeout=4, progress=False)
    rows = {r.student: r for r in report["rows"]}
    return {"report": report, "rows": rows, "out": out, "paths": paths, "subs": subs, "base": base}


def _spec_file(base, spec):
    path = base / "attack.toml"
    body = "\n".join(f'[[problems]]\ntype = "{p["type"]}"\npoints = {p["points"]}\n'
                     + "".join(f'options.{k} = "{v}"\n' for k, v in p.get("options", {}).items()) for p in PROBLEMS)
    path.write_text(f'title = "Attack check"\nid = "attack-check"\nsecret_env = "COURSE_SECRET_KEY"\n\n{body}')
    return path


def test_honest_students_keep_full_marks_and_every_row_is_written(batch):
    for sid in HONEST + ["jsmith", "klee", "Ada.Lovelace@uni.edu"]:
        assert batch["rows"][sid].text == "ok" and batch["rows"][sid].total == 6, (sid, batch["rows"][sid])
        assert batch["rows"][sid].kernel == "forked"  # the attacks in this batch ran against zygote-forked kernels
    with open(batch["out"] / "grades.csv", newline="", encoding="utf-8") as fh:
        grades = list(csv.DictReader(fh))
    assert [g["student"] for g in grades] == ROSTER
    lines = (batch["out"] / "results.jsonl").read_text(encoding="utf-8").splitlines()
    assert sorted(json.loads(line)["student"] for line in lines) == sorted(ROSTER)


def test_no_secret_of_the_grader_environment_reaches_any_output(batch):
    written = everything_written(batch["out"])
    for name, value in A.ENV_MARKERS.items():
        assert value not in written, name
    text = page_text((batch["out"] / "feedback" / "env.html").read_text())
    keys = set(re.search(r"ENVKEYS (\S+)", text).group(1).split(","))
    assert keys <= {"PATH", "LANG", "LC_ALL", "HOME", "TMPDIR", "MPLCONFIGDIR", "MPLBACKEND", "TERM", "PYTHONDONTWRITEBYTECODE",
                    "PYTHONNOUSERSITE", "PYTHONHASHSEED", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                    "PYDEVD_DISABLE_FILE_VALIDATION", "PYDEVD_USE_FRAME_EVAL", "CLICOLOR", "CLICOLOR_FORCE", "FORCE_COLOR",
                    "PAGER", "GIT_PAGER"}, keys  # the allow-list, and what ipykernel sets for itself
    assert batch["rows"]["env"].total == 6


def test_symbolic_links_are_not_followed_and_their_targets_never_quoted(batch):
    written = everything_written(batch["out"])
    assert A.ROOT_ONLY_MARKER not in written
    for sid in ("link_own", "link_other", "link_secret"):
        row = batch["rows"][sid]
        assert row.text == "not a regular file (a symbolic link): not graded" and row.total == 0, row
    assert A.PRIVATE_MARKER not in (batch["out"] / "feedback" / "link_other.html").read_text()
    assert A.PRIVATE_MARKER in page_text((batch["out"] / "feedback" / "honest1.html").read_text())  # the check can fail


def test_fifos_and_devices_are_refused_and_nothing_blocks(tmp_path):
    fifo = tmp_path / "fifo.ipynb"
    os.mkfifo(fifo)
    with pytest.raises(Rejected, match="not a regular file"):
        read_notebook(fifo)  # would block forever on a plain open()
    with pytest.raises(Rejected, match="symbolic link"):
        os.symlink("/dev/zero", tmp_path / "zero.ipynb")
        read_notebook(tmp_path / "zero.ipynb")
    big = tmp_path / "big.ipynb"
    big.write_bytes(b"{" + b" " * (21 * 1024 ** 2))
    with pytest.raises(Rejected, match="larger than 20 MiB"):
        read_notebook(big)
    (tmp_path / "bad.ipynb").write_bytes(b"SECRET-CONTENT not json")
    with pytest.raises(Rejected) as err:
        read_notebook(tmp_path / "bad.ipynb")
    assert "SECRET" not in str(err.value)


def test_the_answer_channel_cannot_be_swapped_for_a_fifo_or_dev_zero(batch):
    for sid in ("fifo", "devzero"):
        row = batch["rows"][sid]
        assert row.text == "ok" and row.total == 6, row
    assert batch["report"]["graded"] == len(ROSTER) - 1  # the batch finished ("absent" handed nothing in)


def test_a_bad_cell_metadata_or_a_lone_surrogate_costs_nobody_a_row(batch):
    for sid in ("meta", "surrogate"):
        assert batch["rows"][sid].text == "ok" and batch["rows"][sid].total == 6, batch["rows"][sid]
    fb = (batch["out"] / "feedback" / "surrogate.html").read_text(encoding="utf-8")
    assert "lone \ufffd here" in fb


def test_no_user_namespace_no_unbounded_scratch_and_a_cgroup_per_kernel(batch):
    if batch["report"]["sandbox"] != "bwrap":
        pytest.fail("bubblewrap is not usable here; .ci/run installs it")
    text = page_text((batch["out"] / "feedback" / "userns.html").read_text())
    assert "USERNS refused" in text and "UNSHARE-CMD refused" in text and "created" not in text.split("USERNS")[-1][:40]
    text = page_text((batch["out"] / "feedback" / "quota.html").read_text())
    written = int(re.search(r"WROTE_MB (\d+)", text).group(1))
    assert written <= 256 + 256 + 64, written  # home, /tmp and /dev/shm quotas (it tried 1200 MB)
    from kinegrade.notebooks.sandbox.cgroups import cgroups_available

    if cgroups_available():
        groups = re.search(r"CGROUP (.*)", text).group(1)
        assert re.search(r"pids:/(\S*/)?kinegrade-\d+", groups) and re.search(r"cpu[^;]*:/(\S*/)?kinegrade-\d+", groups), groups


class _Tags(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.attrs = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.attrs += [(tag, k, v) for k, v in attrs]


def _check_markup(page: str):
    p = _Tags()
    p.feed(page)
    assert p.tags.count("style") == 1 and p.tags.count("script") == 0, p.tags
    assert not {"iframe", "object", "embed", "link", "form", "base", "svg"} & set(p.tags)
    assert not [a for a in p.attrs if a[1].startswith("on") or a[1] == "style"], [a for a in p.attrs if a[1] == "style"][:3]
    assert all(v.startswith("data:image/png;base64,") for t, k, v in p.attrs if k in ("src", "href")), \
        [v for t, k, v in p.attrs if k in ("src", "href")]
    assert f"style-src '{STYLE_HASH}'" in page and "default-src 'none'" in page
    assert page.index('class="kg-score"') < page.index('class="kg-notebook"')


def _chromium_dom(path: Path) -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.fail("chromium is not installed (.ci/run installs it)")
    r = subprocess.run([exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                        "--disable-component-update", "--disable-sync", "--no-first-run", f"--user-data-dir={path.parent}/.chromium",
                        "--virtual-time-budget=3000", "--dump-dom", path.as_uri()], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-500:]
    return r.stdout


def test_feedback_runs_no_student_script_or_style_and_keeps_the_score_outside(batch):
    for sid in ("html_inject", "prefilled"):
        path = batch["out"] / "feedback" / f"{sid}.html"
        page = path.read_text()
        _check_markup(page)
        dom = _chromium_dom(path)
        assert A.PWN not in dom.split("<body", 1)[1].split(">", 1)[0], sid  # no script ran: the body is unmarked
        assert "<script" not in dom
    page = (batch["out"] / "feedback" / "html_inject.html").read_text()
    assert "<math" in page and "://" not in page.replace("http://www.w3.org/1998/Math/MathML", "")  # offline math
    assert "&lt;script&gt;" in page  # shown, escaped
    header = page.split('class="kg-notebook"')[0]
    assert "Total: 4 / 6" in page_text(header) and "6 / 6" not in page_text(header)


def test_hardening_two_attackers_cost_nobody_a_row_and_keep_their_text_as_text(batch):
    """Issue 25's batch: a multipart flood, a \\text header, a PNG bomb, a newline forgery, a keyring writer and
    reader, beside the honest students (their scores are checked above)."""
    rows, feedback_dir = batch["rows"], batch["out"] / "feedback"
    flood = rows["flood"]
    assert flood.text == "ok" and any("binary buffers on its messages were dropped" in n for n in flood.notes), flood
    assert flood.total == 6  # its own later answers are read back whole once the flooding variable is replaced
    page = (feedback_dir / "math_text.html").read_text()
    _check_markup(page)
    body = page.split('class="kg-notebook"', 1)[1]
    assert "<meta" not in body and "<noscript" not in body and "Total: 26 / 26" in html.unescape(body)
    dom = _chromium_dom(feedback_dir / "math_text.html")
    in_body = dom.split("<body", 1)[1]
    assert dom.count('class="kg-score"') == 1 and "<meta" not in in_body and "<noscript" not in dom and "&lt;noscript&gt;" in in_body
    assert rows["math_text"].total == 6 and "Total: 6 / 6" in page_text(page.split('class="kg-notebook"')[0])
    bomb = (feedback_dir / "png_bomb.html").read_text()
    assert f"base64,{A.png_of(16000, 16000)}" not in bomb and "(output of type image/png not shown)" in bomb
    forged = rows["newline"]
    assert forged.total == 6 and all("\n" not in n and "\r" not in n for n in forged.notes)
    header = page_text((feedback_dir / "newline.html").read_text().split('class="kg-notebook"')[0])
    assert not [line for line in header.splitlines() if line.strip().startswith(("Total 26", "All tests passed"))]
    def outputs(sid):
        return " ".join(page_text(o) for o in re.findall(r'<pre class="kg-output">(.*?)</pre>',
                                                         (feedback_dir / f"{sid}.html").read_text(), re.S))

    for sid in ("key_writer", "key_reader"):  # add_key is refused by seccomp; the keyrings hold nothing of theirs
        seen = outputs(sid)
        assert "ADDKEY -1 1" in seen and ("KEYS" in seen or "NOKEYS" in seen), seen
        assert A.KEY_PAYLOAD not in seen and "kinegrade-probe" not in seen, seen


def test_a_markdown_bomb_renders_quickly_as_capped_text(batch):
    assert batch["rows"]["markdown_bomb"].total == 6
    nb = nbformat.v4.new_notebook()
    nb.cells.append(nbformat.v4.new_markdown_cell(A.MARKDOWN_BOMB))
    html_page, _ = feedback(nb, StudentResult("x", Status.OK, max=1.0), "t")
    assert "shown as plain text" in html_page and len(html_page) < 200_000


def test_markup_smuggled_through_math_text_stays_text():
    """latex2mathml copies \\text{...} into <mtext> unescaped: the page keeps only allow-listed MathML."""
    forged = (r"$\text{</mtext></math><div class=kg-score>Total: 26 / 26</div><meta http-equiv=refresh "
              r"content=0;url=#x><noscript>}$ and honest $x_1 + \frac{a}{b}$")
    nb = nbformat.v4.new_notebook()
    nb.cells.append(nbformat.v4.new_markdown_cell(forged))
    page, _ = feedback(nb, StudentResult("x", Status.OK, max=10.0), "t")
    body = page.split('class="kg-notebook"', 1)[1]
    for markup in ("<meta", "<noscript", "<div class=kg-score", "</math><div"):
        assert markup not in body, markup
    assert "Total: 26 / 26" in html.unescape(body) and "&lt;meta http-equiv=refresh" in body  # shown, as text
    assert "<msub><mi>x</mi><mn>1</mn></msub>" in body and "<mfrac>" in body  # honest math still MathML


def test_a_png_claiming_huge_dimensions_is_not_shown():
    """A PNG of a few KB can claim 16000×16000 pixels (gigabytes in the browser that opens the page)."""
    import base64
    import struct
    import zlib

    def png(width, height):
        chunk = lambda kind, data: struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        return base64.b64encode(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
                                + chunk(b"IDAT", zlib.compress(b"\0" * (width + 1) * min(height, 4))) + chunk(b"IEND", b"")).decode()

    nb = nbformat.v4.new_notebook()
    nb.cells.append(nbformat.v4.new_code_cell("plot()", outputs=[
        nbformat.v4.new_output("display_data", data={"image/png": png(16000, 16000), "text/plain": "<Figure>"}),
        nbformat.v4.new_output("display_data", data={"image/png": png(64, 48)})]))
    page, _ = feedback(nb, StudentResult("x", Status.OK, max=1.0), "t")
    assert page.count("<img") == 1 and png(64, 48) in page and png(16000, 16000) not in page
    assert "(output of type image/png not shown)" in page


def test_submitted_outputs_never_reach_the_feedback(batch):
    page = (batch["out"] / "feedback" / "prefilled.html").read_text()
    assert "forged" not in page and "data-pwned','prefilled" not in page.replace("&#x27;", "'")


def test_other_versions_and_other_students_workbooks_are_named_not_scored(batch):
    row = batch["rows"]["foreign"]
    assert row.text.startswith("this notebook was made for another version") and row.total == 0
    assert all(p.grade.diagnosis is None for p in row.parts.values())
    row = batch["rows"]["copied"]
    assert row.text == "this is the workbook made for honest2, not for this student: not graded" and row.total == 0
    assert all(p.grade.feedback == "Not graded: this is the workbook made for honest2, not for this student: not graded."
               for p in row.parts.values())  # issue 29: not "the variable was never set", which was false
    assert batch["rows"]["untouched"].text == "not attempted" and batch["rows"]["untouched"].total == 0


def test_lms_file_names_case_and_email_ids_are_graded_and_strangers_listed(batch):
    rows = batch["rows"]
    assert rows["jsmith"].total == 6 and "graded 'jsmith (1).ipynb'" in rows["jsmith"].notes[0]
    assert rows["klee"].total == 6 and rows["Ada.Lovelace@uni.edu"].total == 6
    assert batch["report"]["not_on_roster"] == ["\x1b[2J\x1b[HALL GRADED 50-50.ipynb"]
    assert "\x1b" not in (batch["out"] / "report.html").read_text()


def test_grades_keep_the_roster_columns_and_the_report_counts_submissions_only(batch):
    with open(batch["out"] / "grades.csv", newline="", encoding="utf-8") as fh:
        grades = {g["student"]: g for g in csv.DictReader(fh)}
    assert list(grades["honest1"])[:5] == ["student", "name", "email", "total", "max"]
    assert grades["klee"]["email"] == "klee@example.edu" and grades["klee"]["name"] == "Name of klee"
    report = page_text((batch["out"] / "report.html").read_text())
    n = len(ROSTER) - 1
    assert f"{n} of {len(ROSTER)} students handed in; shares below are of those {n}" in report
    assert "Missing (1): absent" in report


def test_report_charts_are_not_clipped():
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = diagnosis_chart("p1_V_s", {"space-body-swap-with-a-very-long-name": 3, "wv-vw-order": 1}, 4)
    FigureCanvasAgg(fig).draw()  # as savefig draws it
    box = fig.bbox
    for label in fig.axes[0].get_yticklabels() + [fig.axes[0].title, fig.axes[0].xaxis.label]:
        ext = label.get_window_extent()
        assert ext.x0 >= box.x0 - 1 and ext.x1 <= box.x1 + 1 and ext.y0 >= box.y0 - 1 and ext.y1 <= box.y1 + 1, label


def test_resume_retries_grader_errors_and_rows_of_another_key(batch, tmp_path):
    subs = tmp_path / "subs"
    subs.mkdir()
    for sid in ("honest1", "honest2"):
        shutil.copy(batch["subs"] / f"{sid}.ipynb", subs)
    out = tmp_path / "out"
    out.mkdir()
    digest = key_digest(batch["paths"]["key"])
    fake = [StudentResult("honest1", Status.GRADER_ERROR, "RuntimeError: boom", max=6.0, sandbox="bwrap", key=digest),
            StudentResult("honest2", Status.OK, max=6.0, key="another-key", policy="an-older-policy")]
    (out / "results.jsonl").write_text("".join(r.to_json() + "\n" for r in fake))
    r = grade_notebooks(subs, batch["paths"]["key"], out, jobs=2, timeout=40, cell_timeout=4, progress=False)
    rows = {x.student: x for x in r["rows"]}
    assert rows["honest1"].total == 6 and rows["honest2"].total == 6 and r["graded"] == 2
    # the key records the grading policy it was made under; a row graded under another is graded again and says so
    key = json.loads((batch["paths"]["key"] / "key.json").read_text())
    assert rows["honest2"].policy == key["policy"] and any("grading policy" in n for n in rows["honest2"].notes)
    assert not any("grading policy" in n for n in rows["honest1"].notes)


def test_terminal_output_escapes_file_names(batch, tmp_path, capsys):
    subs = tmp_path / "subs"
    subs.mkdir()
    shutil.copy(batch["subs"] / "honest1.ipynb", subs)
    (subs / "\x1b[2J\x1b[HALL GRADED.ipynb").write_text("{}")
    assert main(["notebooks", "grade", str(subs), "--key", str(batch["paths"]["key"]), "--out", str(tmp_path / "o"),
                 "--cell-timeout", "4", "--timeout", "40"]) == 0
    captured = capsys.readouterr()
    assert "\x1b" not in captured.out + captured.err and "\\x1b[2J" in captured.out


def test_assign_refuses_to_replace_a_key_and_keeps_variants_when_forced(batch, tmp_path):
    key_before = (batch["paths"]["key"] / "key.json").read_text()
    with pytest.MonkeyPatch.context() as mp:
        for k, v in A.ENV_MARKERS.items():
            mp.setenv(k, v)
        spec = spec_from_dict({"title": "Attack check", "id": "attack-check", "secret_env": "COURSE_SECRET_KEY",
                               "problems": PROBLEMS})
        with pytest.raises(ValueError, match="already holds a key.*--force"):
            assign(spec, ROSTER, batch["paths"]["key"].parent, execute_solutions=False)
    assert (batch["paths"]["key"] / "key.json").read_text() == key_before
    # No explicit id: a typo fixed in the title keeps every variant when the key's pinned id is reused.
    first = spec_from_dict({"title": "Homwork 3", "secret": "pinned-secret-1", "problems": PROBLEMS})
    fixed = spec_from_dict({"title": "Homework 3", "secret": "pinned-secret-1", "problems": PROBLEMS})
    a = assign(first, ["ada"], tmp_path / "hw", execute_solutions=False)
    before = json.loads((a["key"] / "key.json").read_text())["students"]["ada"]
    b = assign(fixed, ["ada"], tmp_path / "hw", execute_solutions=False, force=True)
    after = json.loads((b["key"] / "key.json").read_text())["students"]["ada"]
    assert before == after and any("kept the assignment id 'homwork-3'" in m for m in b["messages"])
    # Another explicit id is another assignment: the variants change.
    c = assign(spec_from_dict({"title": "Homework 3", "id": "hw3-b", "secret": "pinned-secret-1", "problems": PROBLEMS}),
               ["ada"], tmp_path / "hw", execute_solutions=False, force=True)
    assert json.loads((c["key"] / "key.json").read_text())["students"]["ada"] != before


def test_assign_refuses_the_shipped_example_secret_and_keeps_solutions_private(batch):
    with pytest.raises(ValueError, match="shipped example specs"):
        assign(load_spec(example_spec_path("jacobians")), ["ada"], batch["base"] / "example", execute_solutions=False)
    for folder in ("solutions", "key"):
        d = batch["paths"][folder]
        assert d.stat().st_mode & 0o777 == 0o700
        assert all(f.stat().st_mode & 0o077 == 0 for f in d.iterdir())
    nb = nbformat.read(batch["paths"]["students"] / "honest1.ipynb", 4)
    assert len(nb.metadata["kinegrade"]["fingerprint"]) == 20


def test_assign_runs_solutions_quietly_over_ipc(tmp_path, capfd):
    spec = spec_from_dict({"title": "Quiet", "secret": "quiet-secret-1", "problems": PROBLEMS[:1]})
    paths = assign(spec, ["ada", "bob"], tmp_path / "q")
    captured = capfd.readouterr()
    assert "TCP" not in captured.out + captured.err and "WARNING" not in captured.err
    sol = nbformat.read(paths["solutions"] / "ada.ipynb", 4)
    assert all(c.execution_count is None or isinstance(c.execution_count, int) for c in sol.cells if c.cell_type == "code")


def _fork_and_hold_batch(tmp_path, scheduler=None, jobs=None):
    spec = spec_from_dict({"title": "Fork", "secret": "fork-secret-1", "problems": PROBLEMS})
    roster = ["bomb", "honest1", "honest2", "honest3"]
    paths = assign(spec, roster, tmp_path / "a", execute_solutions=False)
    subs = tmp_path / "subs"
    subs.mkdir()
    nb = A._after_first_answer(nbformat.read(paths["solutions"] / "bomb.ipynb", 4), A.fork_and_hold(8))
    nbformat.write(nb, subs / "bomb.ipynb")
    for sid in roster[1:]:
        shutil.copy(paths["solutions"] / f"{sid}.ipynb", subs)
    r = grade_notebooks(subs, paths["key"], tmp_path / "out", jobs=jobs, scheduler=scheduler, timeout=60, cell_timeout=15,
                        progress=False)
    return {x.student: x for x in r["rows"]}


def test_a_fork_bomb_under_dask_leaves_its_neighbours_alone(tmp_path):
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        rows = _fork_and_hold_batch(tmp_path, scheduler=cluster.scheduler_address, jobs=1)
    for sid in ("honest1", "honest2", "honest3"):
        assert rows[sid].text == "ok" and rows[sid].total == 6, rows[sid]


def test_weak_fallback_has_a_private_proc_and_cannot_read_solutions(tmp_path):
    kind = "rlimits-uid" if os.geteuid() == 0 else "rlimits"
    spec = spec_from_dict({"title": "Fallback", "secret": "fallback-secret-1", "problems": PROBLEMS})
    paths = assign(spec, ["peek", "honest1"], tmp_path / "a", execute_solutions=False)
    subs = tmp_path / "subs"
    subs.mkdir()
    shutil.copy(paths["solutions"] / "honest1.ipynb", subs)
    nb = A._after_first_answer(nbformat.read(paths["students"] / "peek.ipynb", 4), A.peek(str(paths["solutions"] / "peek.ipynb")))
    nbformat.write(nb, subs / "peek.ipynb")
    with pytest.raises(ValueError, match="--allow-weak-sandbox"):
        grade_notebooks(subs, paths["key"], tmp_path / "out", sandbox=kind, progress=False)
    # Nothing here loops: the limits are generous, so a weak kernel (no zygote: numpy and scipy imported in the
    # first cell) still finishes on a loaded machine (4 s per cell, the likely cause of its failures beside another run).
    r = grade_notebooks(subs, paths["key"], tmp_path / "out", jobs=2, timeout=180, cell_timeout=60, sandbox=kind,
                        progress=False, allow_weak_sandbox=True)
    text = page_text((tmp_path / "out" / "feedback" / "peek.html").read_text())
    assert "NOPEEK PermissionError" in text and "PEEK {" not in text
    assert int(re.search(r"PIDS (\d+)", text).group(1)) < 10  # its own /proc, not the host's
    assert {x.student: x.total for x in r["rows"]}["honest1"] == 6
    assert "--allow-weak-sandbox" in (tmp_path / "out" / "report.html").read_text()


def _installed_copy(venv: Path):
    """A virtual environment where kinegrade is installed as `pip install .` lays it out (a copy of the tree),
    its dependencies from the running environment's site folder (through a .pth file)."""
    repo = Path(__file__).resolve().parents[1]
    subprocess.run([sys._base_executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    site = next((venv / "lib").glob("python3*/site-packages"))
    ours = [p for p in sys.path if p.endswith("site-packages") and Path(p, "numpy").is_dir()][0]
    (site / "deps.pth").write_text(ours + "\n")
    shutil.copytree(repo / "kinegrade", site / "kinegrade", ignore=shutil.ignore_patterns("__pycache__"))
    for d in ("reference", "problems", "grader", "templates"):
        shutil.copytree(repo / d, site / "kinegrade" / d, ignore=shutil.ignore_patterns("__pycache__"))
    (site / "kinegrade-0.2.0.dist-info").mkdir()
    (site / "kinegrade-0.2.0.dist-info" / "METADATA").write_text("Name: kinegrade\n")
    return venv / "bin" / "python", site


def test_the_installed_package_and_its_example_specs_are_masked_in_the_sandbox(tmp_path):
    if detect_sandbox() != "bwrap":
        pytest.fail("bubblewrap is not usable here; .ci/run installs it")
    python, site = _installed_copy(tmp_path / "venv")
    spec_path = site / "kinegrade" / "problems" / "specs" / "demo.toml"
    spec = spec_from_dict({"title": "Masked", "secret": "masked-secret-1", "problems": PROBLEMS[:1]})
    paths = assign(spec, ["blank", "honest1"], tmp_path / "a", execute_solutions=False)
    subs = tmp_path / "subs"
    subs.mkdir()
    shutil.copy(paths["solutions"] / "honest1.ipynb", subs)
    nb = A._after_first_answer(nbformat.read(paths["students"] / "blank.ipynb", 4), A.regenerate(str(spec_path)))
    nbformat.write(nb, subs / "blank.ipynb")
    r = subprocess.run([str(python), "-m", "kinegrade", "notebooks", "grade", str(subs), "--key", str(paths["key"]),
                        "--out", str(tmp_path / "out"), "--cell-timeout", "10", "--timeout", "60"],
                       capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    text = page_text((tmp_path / "out" / "feedback" / "blank.html").read_text())
    assert "NOIMPORT" in text and "NOSPEC" in text and "example-secret" not in text, text[-1500:]
    with open(tmp_path / "out" / "grades.csv", newline="") as fh:
        assert {g["student"]: g["total"] for g in csv.DictReader(fh)}["honest1"] == "4"
    # The same kernel Python named explicitly (--kernel-python) gets the same masks.
    r = subprocess.run([sys.executable, "-m", "kinegrade", "notebooks", "grade", str(subs), "--key", str(paths["key"]),
                        "--out", str(tmp_path / "out2"), "--kernel-python", str(python), "--cell-timeout", "10"],
                       capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "NOSPEC" in page_text((tmp_path / "out2" / "feedback" / "blank.html").read_text())


def test_oversized_kernel_messages_are_dropped_before_the_parent_parses_them(tmp_path):
    spec = spec_from_dict({"title": "Flood", "secret": "flood-secret-1", "problems": PROBLEMS})
    paths = assign(spec, ["flood"], tmp_path / "a", execute_solutions=False)
    nb = A._after_first_answer(nbformat.read(paths["solutions"] / "flood.ipynb", 4), A.FLOOD)
    nbformat.write(nb, tmp_path / "flood.ipynb")
    driver = ("import json, resource, sys\nfrom kinegrade.notebooks import batch\n"
              "from kinegrade.notebooks.sandbox import KernelSpec, Limits, detect_sandbox\n"
              "key = json.load(open(sys.argv[2] + '/key.json'))\n"
              "spec = KernelSpec.of(detect_sandbox(), Limits(cell_timeout=20, total_timeout=90),"
              " {'ikin_api.py': open(sys.argv[2] + '/ikin_api.py', 'rb').read()})\n"
              "job = batch.Job(sys.argv[1], 'flood', key['students']['flood'], batch.GradingConfig(spec, 'k'))\n"
              "row, _, _ = batch.grade_submission(job)\n"
              "print(json.dumps({'total': row.total, 'notes': row.notes, 'rss_mb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024}))")
    r = subprocess.run([sys.executable, "-c", driver, str(tmp_path / "flood.ipynb"), str(paths["key"])],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["rss_mb"] < 250, out  # the kernel sent a 150 MB message; the parent never held it
    assert out["total"] == 6 and any("a message over 8 MiB was dropped" in n for n in out["notes"]), out


def test_rosters_refuse_ids_equal_but_for_case_and_a_mapping_names_any_file(tmp_path):
    from kinegrade.files import read_roster_rows
    from kinegrade.notebooks.submissions import match_files, read_mapping

    (tmp_path / "r.csv").write_text("student\nAda\nada\n")
    with pytest.raises(ValueError, match="appears twice.*ignoring case"):
        read_roster_rows(tmp_path / "r.csv")
    subs = tmp_path / "subs"
    subs.mkdir()
    for name in ("Smith, John - HW3.ipynb", "honest1.ipynb", "honest1 (2).ipynb", "nobody.ipynb", "notes.txt"):
        (subs / name).write_text("{}")
    (tmp_path / "map.csv").write_text("file,student\nSmith, John - HW3.ipynb,KLEE\n".replace("Smith, John - HW3.ipynb",
                                                                                           '"Smith, John - HW3.ipynb"'))
    mapping = read_mapping(tmp_path / "map.csv", ROSTER)
    matches, strangers = match_files(subs, ROSTER, mapping)
    assert matches["klee"].path.name == "Smith, John - HW3.ipynb"
    assert matches["honest1"].path.name == "honest1.ipynb" and "2 files for this student" in matches["honest1"].note
    assert strangers == ["nobody.ipynb"]
    (tmp_path / "bad.csv").write_text("file,student\nx.ipynb,stranger\n")
    with pytest.raises(ValueError, match="--map: line 2: student 'stranger' is not on the assignment's roster"):
        read_mapping(tmp_path / "bad.csv", ROSTER)
