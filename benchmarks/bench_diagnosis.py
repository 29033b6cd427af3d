"""How well the grader names mistakes: precision and recall per diagnosis over generated wrong answers.

    python benchmarks/bench_diagnosis.py [--seeds 40]

Wrong answers come from tests/mistake_builders.py (built from the given data with
modern_robotics and numpy, not from the parts' own mistakes); right answers are every key
typed to 3 significant figures. Prints, per mistake code: how many were made, how many
the grader named correctly (recall), how many of its diagnoses of that code were right
(precision), and the false accepts (a wrong answer given full marks) and false rejects
(a right answer given less), which must both be zero.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from kinegrade import problems  # noqa: E402
from kinegrade.grader import grade  # noqa: E402
from mistake_builders import all_mistakes, significant  # noqa: E402

OPTION_SETS = {"ik-planar-2r": [{"case": "two"}, {"case": "one"}], "ik-spherical-wrist": [{}, {"robot": "random"}],
               "ik-numerical": [{}, {"frame": "space"}, {"robot": "general", "n": 4}], "poe-fk": [{}, {"form": "body"}],
               "dh-fk": [{}, {"robot": "puma-560"}], "matrix-log": [{}, {"case": "near-pi"}]}


def _equivalent(part, wrong):
    a = part.answer
    if wrong.shape != a.shape:
        return False
    if part.kind.is_angles:
        cols = range(a.shape[1])
        return all(any(np.abs((wrong[:, c] - a[:, k] + np.pi) % (2 * np.pi) - np.pi).max() < 1e-2 for k in cols) for c in cols)
    t = part.tolerance
    return bool(np.all(np.abs(wrong - a) <= t.atol + t.rtol * np.abs(a)))


def main(seeds: int) -> None:
    made, named, diagnosed = Counter(), Counter(), Counter()
    false_accepts, false_rejects, rights = [], [], 0
    rng = np.random.default_rng(0)
    noise, noise_named = 0, Counter()
    for t in problems.types():
        for options in OPTION_SETS.get(t, [{}]):
            for seed in range(seeds):
                inst = problems.generate(t, seed, **options)
                for p in inst.parts:
                    rights += 1
                    if grade(p, json.dumps(significant(p.answer, 3).tolist())).score < 1:
                        false_rejects.append((t, seed, p.name))
                for p in inst.parts:  # a wrong answer that is no classic mistake: it must not get a diagnosis
                    if p.kind.is_number:
                        continue
                    junk = p.answer + rng.normal(0, 0.5, p.answer.shape) + 0.3
                    g = grade(p, json.dumps(junk.tolist()))
                    noise += 1
                    if g.diagnosis and g.diagnosis != "wrong-columns":
                        noise_named[g.diagnosis] += 1
                    if g.score >= 1:
                        false_accepts.append((t, seed, p.name, "noise"))
                mistakes = all_mistakes(inst)
                for name, code, wrong in mistakes:
                    part = inst.part(name)
                    if code == "row-vector" or _equivalent(part, wrong):
                        continue
                    if any(n == name and c != code and w.shape == wrong.shape and np.allclose(w, wrong, atol=1e-6)
                           for n, c, w in mistakes):
                        continue  # two codes give the same wrong answer here: no single right diagnosis
                    g = grade(part, json.dumps(wrong.tolist()))
                    made[code] += 1
                    diagnosed[g.diagnosis or "(none)"] += 1
                    if g.diagnosis == code:
                        named[code] += 1
                    if g.score >= 1:
                        false_accepts.append((t, seed, name, code))
    print(f"grader diagnoses over {seeds} seeds per type and option set ({sum(made.values())} wrong answers, "
          f"{rights} right ones typed to 3 significant figures)")
    print(f"{'mistake':<30}{'made':>7}{'named':>8}{'recall':>9}{'precision':>11}")
    for code in sorted(made):
        recall = named[code] / made[code]
        precision = named[code] / diagnosed[code] if diagnosed[code] else float("nan")
        print(f"{code:<30}{made[code]:>7}{named[code]:>8}{recall:>9.1%}{precision:>11.1%}")
    other = sum(v for k, v in diagnosed.items() if k not in made)
    print(f"{'(other or no diagnosis)':<30}{'':>7}{other:>8}")
    print(f"random wrong answers (no classic mistake): {noise}, given a mistake's name: {sum(noise_named.values())} "
          f"{dict(noise_named)}")
    print(f"false accepts (a wrong answer given full marks): {len(false_accepts)}  {false_accepts[:5]}")
    print(f"false rejects (a right answer typed to 3 s.f. given less): {len(false_rejects)}  {false_rejects[:5]}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=40)
    main(parser.parse_args().seeds)
