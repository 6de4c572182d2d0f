"""Calls through a function address: how compiled code reaches code compiled apart.

The engine is compiled once and cached; a tip-sample model (or a user's force law) is
compiled on its own, on first use, as a C-callable ``numba.cfunc`` with the one entry
signature below, and the engine calls it through its address (an int64 held in the
engine's integer parameters). So the engine's compilation does not grow with the model
library, a model compiles once whatever engine uses it, and a function supplied at run
time plugs in without recompiling anything else. The price is an indirect call that
cannot be inlined (a few ns).

Entry signature (C ABI)::

    double entry(int64 op, int64 branch, double x, double y,
                 double *aux, int64 n_aux, double *p, int64 n_p)

``op`` selects what the entry computes; the meaning of the other arguments is the
caller's contract (interactions.base for tip-sample models).
"""
from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

__all__ = ["ENTRY_SIGNATURE", "AUX_SIGNATURE", "call_entry", "call_aux_entry"]

ENTRY_SIGNATURE = types.float64(types.int64, types.int64, types.float64, types.float64,
                                types.CPointer(types.float64), types.int64,
                                types.CPointer(types.float64), types.int64)

# the derivative entry of a model with internal (auxiliary) states:
#   double aux_entry(int64 branch, double x, double y, double *aux, int64 n_aux,
#                    double *p, int64 n_p, double *out)   (writes out[0:n_aux])
AUX_SIGNATURE = types.float64(types.int64, types.float64, types.float64,
                              types.CPointer(types.float64), types.int64,
                              types.CPointer(types.float64), types.int64,
                              types.CPointer(types.float64))


@intrinsic
def call_entry(typingctx, address, op, branch, x, y, aux, p):
    """``entry(op, branch, x, y, aux.data, aux.size, p.data, p.size)`` for the entry at
    ``address`` (int64); aux and p are 1-d contiguous float64 arrays."""
    for a in (aux, p):
        if not (isinstance(a, types.Array) and a.ndim == 1 and a.dtype == types.float64):
            return None
    sig = types.float64(types.int64, types.int64, types.int64, types.float64, types.float64,
                        aux, p)

    def codegen(context, builder, signature, args):
        i64, dbl = ir.IntType(64), ir.DoubleType()
        fnty = ir.FunctionType(dbl, [i64, i64, dbl, dbl, dbl.as_pointer(), i64,
                                     dbl.as_pointer(), i64])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        a = context.make_array(signature.args[5])(context, builder, args[5])
        q = context.make_array(signature.args[6])(context, builder, args[6])
        return builder.call(fn, [args[1], args[2], args[3], args[4], a.data, a.nitems,
                                 q.data, q.nitems])

    return sig, codegen


@intrinsic
def call_aux_entry(typingctx, address, branch, x, y, aux, p, out):
    """``aux_entry(branch, x, y, aux.data, aux.size, p.data, p.size, out.data)`` for the
    derivative entry at ``address``; aux, p and out are 1-d float64 arrays (out as long
    as aux)."""
    for a in (aux, p, out):
        if not (isinstance(a, types.Array) and a.ndim == 1 and a.dtype == types.float64):
            return None
    sig = types.float64(types.int64, types.int64, types.float64, types.float64, aux, p, out)

    def codegen(context, builder, signature, args):
        i64, dbl = ir.IntType(64), ir.DoubleType()
        fnty = ir.FunctionType(dbl, [i64, dbl, dbl, dbl.as_pointer(), i64, dbl.as_pointer(),
                                     i64, dbl.as_pointer()])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        a = context.make_array(signature.args[4])(context, builder, args[4])
        q = context.make_array(signature.args[5])(context, builder, args[5])
        o = context.make_array(signature.args[6])(context, builder, args[6])
        return builder.call(fn, [args[1], args[2], args[3], a.data, a.nitems, q.data, q.nitems,
                                 o.data])

    return sig, codegen
