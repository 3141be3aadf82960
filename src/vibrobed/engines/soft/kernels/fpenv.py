"""Subnormal floats kept out of the kernels by the CPU itself (flush-to-zero).

In free flight and in resting contacts the higher Gear derivatives (and the
velocities of a bed at rest) decay geometrically into subnormal numbers, which x86
CPUs process ~100× slower. On x86-64 every kernel therefore runs with the FTZ and DAZ
bits of MXCSR set (results below 2.2e-308 become 0, subnormal inputs read as 0) and
restores the caller's MXCSR before it returns, so NumPy and Python code never see the
changed mode. That costs nothing per operation; 2.2e-308 is ~300 orders of magnitude
below any physical scale of the model (mm, cs).

Elsewhere (no MXCSR) ``HARDWARE_FTZ`` is False and the integrators flush small
derivatives in software instead (see ``integrators.TINY``).
"""

from __future__ import annotations

import platform

from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

HARDWARE_FTZ = platform.machine().lower() in ("x86_64", "amd64")
FTZ_DAZ = 0x8040  # MXCSR bit 15 (flush to zero) | bit 6 (denormals are zero)


def _mxcsr_call(builder, name, ptr):
    fnty = ir.FunctionType(ir.VoidType(), [ir.PointerType(ir.IntType(8))])
    fn = builder.module.declare_intrinsic(name, fnty=fnty)
    builder.call(fn, [builder.bitcast(ptr, ir.PointerType(ir.IntType(8)))])


@intrinsic
def _get_mxcsr(typingctx):
    def codegen(context, builder, signature, args):
        ptr = builder.alloca(ir.IntType(32))
        _mxcsr_call(builder, "llvm.x86.sse.stmxcsr", ptr)
        return builder.load(ptr)

    return types.uint32(), codegen


@intrinsic
def _set_mxcsr(typingctx, value):
    def codegen(context, builder, signature, args):
        ptr = builder.alloca(ir.IntType(32))
        builder.store(args[0], ptr)
        _mxcsr_call(builder, "llvm.x86.sse.ldmxcsr", ptr)
        return context.get_dummy_value()

    return types.void(types.uint32), codegen


if HARDWARE_FTZ:

    @njit(cache=True)
    def ftz_enter():
        """Set FTZ and DAZ; return the previous MXCSR for :func:`ftz_exit`."""
        old = _get_mxcsr()
        _set_mxcsr(old | types.uint32(FTZ_DAZ))
        return old

    @njit(cache=True)
    def ftz_exit(old):
        """Restore the MXCSR saved by :func:`ftz_enter`."""
        _set_mxcsr(old)

    @njit(cache=True)
    def mxcsr():
        """The current MXCSR (for tests)."""
        return _get_mxcsr()

else:  # pragma: no cover - exercised on non-x86 machines only

    @njit(cache=True)
    def ftz_enter():
        return 0

    @njit(cache=True)
    def ftz_exit(old):
        pass

    @njit(cache=True)
    def mxcsr():
        return 0
