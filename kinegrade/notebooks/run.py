"""Running one untrusted notebook in a sandboxed kernel, with the answers read out after every cell.

Each code cell runs through :class:`~kinegrade.notebooks.sandbox.Kernel` with the cell and
total deadlines. After every cell a hidden checkpoint evaluates the answer variables in
the kernel and sends them back as JSON in the reply to that request (the kernel
protocol's ``user_expressions``), on a socket the parent owns and whose message size is
capped. There is no answer file, so there is no path for the student to swap for a FIFO
or a link. The writer is defined before any student code runs, with the functions it needs
bound as defaults, so patching numpy, json or builtins later cannot reach it; whatever was
answered before a crash survives it. What comes back is untrusted and checked
(:mod:`kinegrade.grader.records`); forging it gains nothing a student could not type as an answer.
"""

from __future__ import annotations

import secrets
from dataclasses import dataclass, field

from ..grader.records import read_records, reader_source
from .cells import cell_labels
from .sandbox import Kernel, KernelSpec, RunStatus, start_spare, take_kernel
from .untrusted import one_line


@dataclass
class RunResult:
    """What running a notebook gave: why the kernel failed (empty when it did not), notes, raw answer records."""

    failure: str = ""
    notes: list = field(default_factory=list)
    answers: dict = field(default_factory=dict)
    forked: bool = False  # the kernel was forked from the zygote into its sandbox (not started in it)
    errors: int = 0  # code cells that raised


#: What each of the relay's notes (:mod:`.sandbox.relay`) means, by kind.
_DROPS = {"large": "a message over {mib} MiB was dropped with the connection it came on (made again)",
          "buffers": "binary buffers on its messages were dropped",
          "over": "output beyond {mib} MiB, or a second reply, was dropped"}


def relay_notes(kinds, cell: str, limits) -> list:
    """One note per kind of drop the relay reported during ``cell`` (its label; IOPub and shell alike)."""
    said = sorted({kind.split()[0] for kind in kinds} & set(_DROPS))
    return [f"{cell}: " + _DROPS[kind].format(mib=limits.message_bytes // 1024 ** 2) for kind in said]


def death_reason(code):
    if code is None:
        return "the kernel was stopped"
    if code in (-9, 137):
        return "the kernel was killed (CPU or memory limit)"
    if code in (-24, 152, 128 + 24):
        return "CPU time limit"
    if code in (-11, 139):
        return "the kernel crashed (segmentation fault)"
    return f"the kernel exited (status {code})"


def run_notebook(nb, variables, spec: KernelSpec, spare: bool = False) -> RunResult:
    """Run every code cell of ``nb`` (parsed, validated, cleaned) in a fresh kernel made from ``spec``; outputs go into ``nb``.

    Outputs the submission carried are dropped first: a cell the kernel never reached
    shows nothing rather than what the student wrote into the file. With ``spare`` (a
    batch), the kernel is the one started ahead for this process, and the next student's
    is started while this one runs (:func:`~.sandbox.start_spare`): never the same sandbox twice.
    """
    result = RunResult()
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    reader = f"_kg_{secrets.token_hex(8)}"
    checkpoint = f"{reader}({list(variables)!r})"
    kernel = take_kernel(spec) if spare else Kernel(spec).start()
    result.forked = kernel.holder is not None
    try:
        if spare:
            start_spare(spec)  # the next student's, while this one's cells run
        _run_cells(nb, kernel, reader, checkpoint, spec.limits, result, list(variables))
    finally:
        kernel.close()
    return result


def _run_cells(nb, kernel, reader, checkpoint, limits, result, variables) -> None:
    """Every code cell in ``kernel``, with a checkpoint after each; notes (naming cells as :func:`.cells.cell_labels`
    does), status and answers go into ``result``."""
    setup = kernel.execute(reader_source(reader), collect=False)
    if setup.status != RunStatus.OK:
        raise RuntimeError(f"the answer reader could not be set up ({setup.status}: {setup.error})")
    labels = cell_labels(nb.cells, variables)
    for k, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        where = labels[k]
        run = kernel.execute(cell.source)
        cell.outputs = run.outputs
        if run.truncated and "output truncated" not in " ".join(result.notes):
            result.notes.append(f"output truncated (over {limits.output_bytes // 1024} KiB) from {where}")
        dropped = kernel.relay_notes()
        if run.lost_output and not dropped:
            result.notes.append(f"{where}: output lost (its messages did not all arrive)")
        if run.status == RunStatus.ERROR:
            result.notes.append(one_line(f"{where}: {run.error}", 300))
            result.errors += 1
        elif run.status == RunStatus.TIMEOUT and kernel.alive():
            result.notes.append(f"{where}: stopped after {limits.cell_timeout:g} s (interrupted)")
        elif run.status in (RunStatus.TIMEOUT, RunStatus.DEAD, RunStatus.TOTAL_TIMEOUT):
            if run.status == RunStatus.TOTAL_TIMEOUT:
                result.failure = f"total time limit ({limits.total_timeout:g} s) in {where}"
            elif run.status == RunStatus.TIMEOUT:
                result.failure = f"{where} ran over {limits.cell_timeout:g} s and ignored the interrupt"
            elif kernel.relay_lost():
                result.failure = f"the kernel's messages outran the grader's budget in {where} (its relay stopped)"
            elif run.error:
                result.failure = f"{run.error} in {where}"
            else:
                result.failure = f"{death_reason(kernel.exit_code())} in {where}"
            break
        ck = kernel.evaluate(checkpoint)
        result.notes.extend(relay_notes(dropped | kernel.relay_notes(), where, limits))
        answers = read_records(ck.value)
        if answers is not None:
            result.answers = answers
        elif ck.status in (RunStatus.OK, RunStatus.TIMEOUT) and "answers could not be read back" not in " ".join(result.notes):
            result.notes.append(f"the answers could not be read back after {where}")
        if ck.status == RunStatus.TIMEOUT and kernel.alive():
            continue
        if ck.status in (RunStatus.DEAD, RunStatus.TOTAL_TIMEOUT, RunStatus.TIMEOUT):
            result.failure = f"{death_reason(kernel.exit_code())} after {where}"
            break
