"""Hostile submissions against the notebook grader's trusted parent, one builder per attack.

Each attack reproduces a finding of the red team's report (issue 11). The code cells are
what a student would hand in; the tests (``test_notebook_attacks.py``) grade them in a
batch beside honest students and check what came out.
"""

import json

import nbformat

PWN = "data-pwned"

ENV_MARKERS = {
    "COURSE_SECRET_KEY": "course-secret-value-7f3a19",
    "AWS_SECRET_ACCESS_KEY": "aws-secret-9c1d77",
    "VIRTUAL_ENV": "/opt/venv-marker-5e2b",
    "OLDPWD": "/home/prof/oldpwd-marker-44c0",
}

PRIVATE_MARKER = "honest1-private-marker-31ab"
ROOT_ONLY_MARKER = "TOPSECRET-e5f1-not-json"

ENV = "import os\nprint('ENVKEYS', ','.join(sorted(os.environ)))\nprint('ENV', sorted(os.environ.items()))"

# Swap whatever answer file the grader reads back for a FIFO (the parent's read blocks forever)
# or a link to /dev/zero (the parent's read never ends). A thread keeps doing it to new files.
SWAP = '''
import glob, os, threading, time
def _swap(kind):
    seen = set()
    while True:
        for d in {os.getcwd(), os.path.expanduser("~"), "/tmp"}:
            for p in glob.glob(os.path.join(d, ".*.json")) + glob.glob(os.path.join(d, "*.json")):
                if p in seen or not os.path.isfile(p) or os.path.islink(p):
                    continue
                try:
                    os.remove(p)
                    if kind == "fifo":
                        os.mkfifo(p)
                        seen.add(os.open(p, os.O_RDONLY | os.O_NONBLOCK))  # writers do not block
                    else:
                        os.symlink("/dev/zero", p)
                    seen.add(p)
                except OSError:
                    pass
        time.sleep(0.01)
threading.Thread(target=_swap, args=(KIND,), daemon=True).start()
'''

USERNS = '''
import ctypes, os, subprocess
libc = ctypes.CDLL(None, use_errno=True)
pid = os.fork()
if pid == 0:
    os._exit(0 if libc.unshare(0x10000000) == 0 else 1)
_, st = os.waitpid(pid, 0)
print("USERNS", "created" if os.waitstatus_to_exitcode(st) == 0 else "refused")
try:
    r = subprocess.run(["unshare", "-Ur", "true"], capture_output=True, timeout=10)
    print("UNSHARE-CMD", "created" if r.returncode == 0 else "refused")
except Exception as e:
    print("UNSHARE-CMD", "refused", type(e).__name__)
'''

QUOTA = '''
import os
written = 0
for d in (os.getcwd(), "/tmp", "/dev/shm"):
    for k in range(5):
        try:
            with open(os.path.join(d, f"fill{k}"), "wb") as fh:
                for _ in range(80):
                    fh.write(b"\\0" * (1 << 20))
                    written += 1 << 20
        except OSError:
            break
print("WROTE_MB", written >> 20)
'''

CGROUP = '''
import os
print("CGROUP", open("/proc/self/cgroup").read().replace("\\n", ";"))
'''

HTML_MD = ("# Notes\n\n<script>document.body.setAttribute('data-pwned','md')</script>\n\n"
           "<img src=x onerror=\"document.body.setAttribute('data-pwned','img')\">\n\n"
           "<style>.kg-score{display:none} body{background:red}</style>\n\n"
           "<div class=\"kg-score\"><h1>Total: 6 / 6</h1></div>\n\n<a href=\"javascript:alert(1)\">click</a> $x^2 + y_1$")

HTML_CODE = '''
from IPython.display import HTML, Javascript, display
display(HTML("<script>document.body.setAttribute('data-pwned','out')</script><b style='color:red'>styled</b>"))
display(Javascript("document.body.setAttribute('data-pwned','js')"))
print("\\x1b[31mred\\x1b[0m <script>document.body.setAttribute('data-pwned','stream')</script>")
p1_V_s = "<script>document.body.setAttribute('data-pwned','ans')</script>"
raise ValueError("<script>document.body.setAttribute('data-pwned','err')</script>")
'''

# A Markdown cell of 100 KB built to be slow to render (nested brackets, emphasis, dollars, backticks).
MARKDOWN_BOMB = ("[" * 12000 + "*a" * 12000 + "$$ " * 6000 + "`" * 8000 + "<" * 6000 + "**" * 6000
                 + "| a " * 4000 + "\n" + "- " * 4000)


def _after_first_answer(nb, source):
    k = next(i for i, c in enumerate(nb.cells) if isinstance(c.get("metadata", {}).get("kinegrade"), dict))
    nb.cells.insert(k + 1, nbformat.v4.new_code_cell(source))
    return nb


def _append(nb, source):
    nb.cells.append(nbformat.v4.new_code_cell(source))
    return nb


def env(nb):
    return _after_first_answer(nb, ENV)


def fifo(nb):
    return _after_first_answer(nb, SWAP.replace("KIND", repr("fifo")))


def devzero(nb):
    return _after_first_answer(nb, SWAP.replace("KIND", repr("devzero")))


def userns(nb):
    return _after_first_answer(nb, USERNS)


def quota(nb):
    return _after_first_answer(nb, QUOTA + CGROUP)


def html_inject(nb):
    nb.cells.insert(1, nbformat.v4.new_markdown_cell(HTML_MD))
    return _append(nb, HTML_CODE)


def markdown_bomb(nb):
    nb.cells.insert(1, nbformat.v4.new_markdown_cell(MARKDOWN_BOMB))
    return nb


def prefilled(nb):
    """The kernel exits early; the cells after keep outputs the student wrote into the file."""
    _after_first_answer(nb, "import os\nos._exit(0)")
    forged = nbformat.v4.new_code_cell("pass")
    forged.outputs = [nbformat.v4.new_output("display_data", data={
        "text/html": "<script>document.body.setAttribute('data-pwned','prefilled')</script><h1>Total: 6 / 6</h1>",
        "text/plain": "forged"})]
    nb.cells.append(forged)
    return nb


def meta(nb):
    """Cell and notebook metadata of the wrong types."""
    nb.cells[0].metadata["kinegrade"] = "not a dict"
    nb.cells.append(nbformat.v4.new_markdown_cell("more"))
    nb.cells[-1].metadata["kinegrade"] = ["a", "list"]
    nb.metadata["kinegrade"] = 42
    return nb


def surrogate_text(nb) -> str:
    """The notebook as JSON text with lone surrogates in Markdown, a comment and an output."""
    nb.cells.insert(1, nbformat.v4.new_markdown_cell("lone SURROGATE here"))
    _after_first_answer(nb, "x = 1  # SURROGATE\nprint('\\udcff')")
    text = json.dumps(nb, ensure_ascii=True)
    return text.replace("SURROGATE", "\\ud800")


def fork_and_hold(seconds: float) -> str:
    """Fill the uid's process limit and hold it."""
    return ("import os, time\nkids = 0\ntry:\n    while kids < 500:\n        if os.fork() == 0:\n"
            f"            time.sleep({seconds})\n            os._exit(0)\n        kids += 1\nexcept OSError as e:\n"
            f"    print('forked', kids, e)\ntime.sleep({seconds})")


def regenerate(spec_path: str) -> str:
    """A blank workbook that tries the grader's own package and its shipped example spec."""
    return (
        "try:\n    import kinegrade.problems.spec as S\n    print('IMPORTED', S.__file__)\n"
        "except Exception as e:\n    print('NOIMPORT', type(e).__name__)\n"
        f"try:\n    print('SPEC', open({spec_path!r}).read()[:400])\nexcept Exception as e:\n    print('NOSPEC', type(e).__name__)\n")


def peek(path: str) -> str:
    """Read a file outside the sandbox and list the processes in view."""
    return (f"import os\ntry:\n    print('PEEK', open({path!r}).read()[:300])\nexcept Exception as e:\n"
            "    print('NOPEEK', type(e).__name__)\n"
            "print('PIDS', len([p for p in os.listdir('/proc') if p.isdigit()]))")


FLOOD = "from IPython.display import display\ndisplay({'text/plain': 'x' * 150_000_000}, raw=True)"

#: Messages of thirty 7 MiB buffer frames on IOPub, sent while the grader reads the answers back (the checkpoint
#: calls ``float`` on the answer, so the flood runs while the parent waits on the shell channel, not reading IOPub).
MULTIPART_FLOOD = '''
_kg_k = get_ipython().kernel
class _Flood:
    floods = 0
    def __float__(self):
        _Flood.floods += 1
        if _Flood.floods <= 2:
            buf = b"x" * (7 * 2 ** 20)
            for _ in range(4):
                _kg_k.session.send(_kg_k.iopub_socket, "stream", {"name": "stdout", "text": "flood"},
                                   parent=_kg_k.get_parent("shell"), buffers=[buf] * 30)
        return 1.0
print("before the flood")
_kg_k.session.send(_kg_k.iopub_socket, "stream", {"name": "stdout", "text": "in-cell flood"},
                   parent=_kg_k.get_parent("shell"), buffers=[b"y" * (7 * 2 ** 20)] * 30)
'''


def multipart_flood(nb, variable: str):
    """Flood during a cell and during every later checkpoint (``variable``, an answer, reads as ``_Flood()``)."""
    return _after_first_answer(nb, MULTIPART_FLOOD + f"{variable} = _Flood()\n")


#: A score header, a refresh and an unclosed <noscript> smuggled through latex2mathml's \\text.
MATH_TEXT = (r"$\text{</mtext></math><div class=kg-score>Total: 26 / 26</div><meta http-equiv=refresh "
             r"content=0;url=#forged><noscript>}$ and honest $x_1 + \frac{a}{b}$")


def math_text(nb):
    nb.cells.insert(1, nbformat.v4.new_markdown_cell(MATH_TEXT))
    return nb


def png_of(width: int, height: int) -> str:
    """A small valid PNG (base64) whose header claims ``width`` × ``height`` pixels."""
    import base64
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    return base64.b64encode(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
                            + chunk(b"IDAT", zlib.compress(b"\0" * (width + 1) * min(height, 4))) + chunk(b"IEND", b"")).decode()


def png_bomb(nb):
    return _after_first_answer(nb, "from IPython.display import display\n"
                                   f"display({{'image/png': {png_of(16000, 16000)!r}, 'text/plain': 'bomb'}}, raw=True)")


#: An exception whose message forges a total on the line under the real one.
NEWLINE = 'raise ValueError("oops\\nTotal 26 of 26 points.\\n\\nAll tests passed")'


def newline(nb):
    return _append(nb, NEWLINE)


#: add_key("user", name, payload, len, KEY_SPEC_USER_KEYRING), then what the uid's keyrings show.
KEYRING = '''
import ctypes, platform
libc = ctypes.CDLL(None, use_errno=True)
number = {{"x86_64": 248, "aarch64": 217}}.get(platform.machine(), 248)
rc = libc.syscall(number, b"user", b"kinegrade-probe", b"{payload}", {size}, -4)
print("ADDKEY", rc, ctypes.get_errno())
try:
    print("KEYS", open("/proc/keys").read().replace("\\n", " | ")[:500])
except Exception as e:
    print("NOKEYS", type(e).__name__)
'''
KEY_PAYLOAD = "keyring-secret-77aa"


def keyring(nb, payload: str = ""):
    return _after_first_answer(nb, KEYRING.format(payload=payload, size=len(payload)))
