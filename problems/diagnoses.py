"""The diagnoses the grader gives: each mistake code, the sentence a student reads, and what it earns by default.

A course sets its own shares in a spec's ``[grading] credit`` table (:mod:`.policy`); ``kinegrade list
--diagnoses`` prints these codes with their sentences.
"""

from __future__ import annotations


#: The mistake codes the grader knows, each with its default feedback.
MISTAKE_CODES = {
    "twist-order-swapped": "Your rows are ordered [v; ω] (linear part first); the question uses [ω; v] (angular part first), or the other way round.",
    "space-body-swapped": "This is the body-frame answer; the question asks for the space frame (or the other way round).",
    "transposed": "Your matrix is the transpose of the answer.",
    "inverse": "Your transform is the inverse of the answer (T⁻¹ instead of T).",
    "degrees": "These angles look like degrees; the question expects radians.",
    "sign-flipped": "Your answer has the opposite sign: check the direction of the axis or of the rotation.",
    "product-order": "The exponentials are multiplied in the wrong order.",
    "missing-home": "The home pose M is missing from your product of exponentials.",
    "row-vector": "You typed a row; the answer is a column vector, typed [[a], [b], ...] or [a; b; ...].",
    "dh-convention-swapped": "This is the answer for the other DH convention (standard vs modified/Craig).",
    "geometric-vs-space-jacobian": "This is the geometric Jacobian [v; ω] at the tool; the question asks for the space Jacobian [ω; v] (or the other way round).",
    "wrong-columns": "Some columns of your Jacobian are wrong.",
    "insufficient-precision": "Your answer is close but not within the tolerance: give more digits.",
    "other-ik-branch": "This is a valid solution, on another branch than the one asked for.",
    "angle-wrapped": "Your angles differ from the answer by multiples of 2π.",
    "first-iterate": "These are the angles after the first Newton–Raphson step; the question asks for the angles the method converges to.",
    "order-reversed": "Your values are in the reverse order: the question asks for them longest first.",
    "wrench-as-twist": "You mapped the wrench as a twist, with [Ad_{T_ab}]; a wrench maps with the transpose of the other adjoint: F_a = [Ad_{T_ba}]ᵀ F_b.",
}

#: The share of a part's points a diagnosis earns unless the course sets another (``[grading] credit``);
#: every other diagnosis earns nothing by default.
DEFAULT_CREDIT = {"other-ik-branch": 1.0, "angle-wrapped": 1.0, "row-vector": 1.0}


def check_credit(where: str, credit) -> dict:
    """Credit per diagnosis, checked: known mistake codes, each a share from 0 to 1.

    Examples
    --------
    >>> check_credit("credit", {"transposed": 0.5})
    {'transposed': 0.5}
    """
    if not isinstance(credit, dict):
        raise ValueError(f"{where}: expected a table of mistake code = share; got {credit!r}")
    out = {}
    for code, share in credit.items():
        if code not in MISTAKE_CODES:
            raise ValueError(f"{where}.{code}: not a diagnosis the grader gives (`kinegrade list --diagnoses` lists them)")
        if isinstance(share, bool) or not isinstance(share, (int, float)) or not 0 <= share <= 1:
            raise ValueError(f"{where}.{code}: expected a share of the part's points from 0 to 1; got {share!r}")
        out[code] = float(share)
    return out
