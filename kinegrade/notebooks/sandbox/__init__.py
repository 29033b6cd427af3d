"""Where an untrusted notebook runs: the sandbox, and the kernel in it.

- :mod:`.launch`: the sandboxes (bubblewrap, the weak fallbacks), their limits, environment and interpreter;
- :mod:`.kernel`: one kernel from a :class:`KernelSpec`; :mod:`.follow`: its requests followed under deadlines
  (:class:`RunStatus`); :mod:`.relay`: the budgeted relay between a student's kernel and the grader;
- :mod:`.zygote`: kernels forked from a pre-imported interpreter into each fresh sandbox;
- :mod:`.spare`: the next student's kernel started ahead;
- :mod:`.uids` (a uid per kernel), :mod:`.cgroups` (a control group per kernel), :mod:`.seccomp` (the filter).
"""

from .kernel import CellRun, Kernel, KernelSpec, RunStatus
from .launch import HOME, KINDS, WEAK, KernelPython, Limits, describe_sandbox, detect_sandbox, kernel_env, kernel_python
from .spare import start_spare, take_kernel

__all__ = ["Kernel", "KernelSpec", "CellRun", "RunStatus", "Limits", "KernelPython", "kernel_python", "kernel_env",
           "detect_sandbox", "describe_sandbox", "WEAK", "KINDS", "HOME", "take_kernel", "start_spare"]
