"""Four float64 lanes, one per action, for the CMAC model's sweep (:mod:`learners._sweep`: the four
rows of a cell in one pass).

A *vector* is the four values of one field of a cell's four actions: in compiled code a numba
type whose value is an LLVM ``<4 x double>`` (:class:`Lanes`; numba's extension API, with the
operations as :func:`numba.extending.intrinsic`), so that LLVM emits one vector instruction where
the scalar code had four and keeps loop-carried vectors in vector registers (a tuple of four
floats would be split into scalars at every loop edge); a *mask* (:class:`LaneMask`, LLVM
``<4 x i64>``, all ones or zeros a lane) selects lanes. Every operation is the IEEE operation of
the scalar code lane by lane (``fadd``, ``fsub``, ``fmul``, ``fdiv``, ``llvm.sqrt``, ordered
compares, ``select``), never fused (numba emits no contraction flags, so LLVM forms no FMA):
each lane's result has the bits the scalar code computes. The IR is target-neutral: on
AVX-512, on AVX2 and on a machine with neither (SSE2: pairs of 2-lane operations) LLVM lowers it
to what the machine has, with the same bits (tests/learners/test_sweep_reference.py compiles it
for other CPUs).

Loads and stores take an array whose last axis is the action (C-contiguous, ``A = 4``) and the
indices of all axes but the last: :func:`vload` reads the four actions of that entry as one
unaligned 32-byte load, without bounds checks (the callers index inside the arrays).

Without JIT (``NUMBA_DISABLE_JIT=1``) an intrinsic cannot be called, so the same names are
Python functions on tuples of four floats (and of four bools for masks): Python's float
arithmetic is the same IEEE double arithmetic, so the same bits; a division by zero and the
square root of a negative number give IEEE's infinities and NaN instead of raising (masked-off
lanes compute them, as the compiled lanes do).
"""

import numba

A = 4

if numba.config.DISABLE_JIT:
    import math

    def nonneg(i):
        """i (an index known not to be negative)."""
        return i

    def fixed(arr, axis, n):
        """Nothing (``arr.shape[axis]`` is n)."""

    def vload(arr, idx):
        """The four actions of ``arr[idx]`` (Python floats: stores to ``arr`` leave them as loaded)."""
        return tuple(arr[idx].tolist())

    def vgather(values, k, cells, idx):
        """(values[k, cells[idx][lane]] for each lane)."""
        return tuple(values[k, cells[idx]].tolist())

    def vstore(arr, idx, v):
        """``arr[idx][:] = v``."""
        arr[idx] = v

    def vcount(arr, idx):
        """The four ints of ``arr[idx]`` as floats."""
        return tuple(float(x) for x in arr[idx].tolist())

    def vpack(a, b, c, d):
        """The vector (a, b, c, d)."""
        return (float(a), float(b), float(c), float(d))

    def vsplat(x):
        """The vector (x, x, x, x)."""
        x = float(x)
        return (x, x, x, x)

    def vlane(v, lane):
        """Lane ``lane`` of the vector v (a float)."""
        return v[lane]

    def _div(x, y):
        """x / y with IEEE results where Python raises (y == 0: +-inf, or NaN for 0 / 0)."""
        if y != 0.0 or math.isnan(y):
            return x / y
        if x == 0.0 or math.isnan(x):
            return math.nan
        return math.copysign(math.inf, x) * math.copysign(1.0, y)

    def _sqrt(x):
        """IEEE square root (NaN below -0.0, where Python raises)."""
        return math.sqrt(x) if x >= 0.0 or x != x else math.nan

    def vadd(x, y):
        return (x[0] + y[0], x[1] + y[1], x[2] + y[2], x[3] + y[3])

    def vsub(x, y):
        return (x[0] - y[0], x[1] - y[1], x[2] - y[2], x[3] - y[3])

    def vmul(x, y):
        return (x[0] * y[0], x[1] * y[1], x[2] * y[2], x[3] * y[3])

    def vdiv(x, y):
        return (_div(x[0], y[0]), _div(x[1], y[1]), _div(x[2], y[2]), _div(x[3], y[3]))

    def vsqrt(x):
        return (_sqrt(x[0]), _sqrt(x[1]), _sqrt(x[2]), _sqrt(x[3]))

    def vabs(x):
        return (abs(x[0]), abs(x[1]), abs(x[2]), abs(x[3]))

    def vlt(x, y):
        return (x[0] < y[0], x[1] < y[1], x[2] < y[2], x[3] < y[3])

    def vge(x, y):
        return (x[0] >= y[0], x[1] >= y[1], x[2] >= y[2], x[3] >= y[3])

    def veq(x, y):
        return (x[0] == y[0], x[1] == y[1], x[2] == y[2], x[3] == y[3])

    def vne(x, y):
        return (x[0] != y[0], x[1] != y[1], x[2] != y[2], x[3] != y[3])

    def wclear(arr, idx, sets, sidx):
        """``arr[idx] &= ~sets[sidx]`` (four uint64 words)."""
        arr[idx] &= ~sets[sidx]

    def vbits(arr, idx, bit):
        """The mask of the lanes whose word of ``arr[idx]`` has a bit of ``bit`` set."""
        return tuple(int(x) & int(bit) != 0 for x in arr[idx].tolist())

    def vand(x, y):
        return (x[0] and y[0], x[1] and y[1], x[2] and y[2], x[3] and y[3])

    def vandnot(x, y):
        """x and not y."""
        return (x[0] and not y[0], x[1] and not y[1], x[2] and not y[2], x[3] and not y[3])

    def vany(x):
        return x[0] or x[1] or x[2] or x[3]

    def vall(x):
        return x[0] and x[1] and x[2] and x[3]

    def vselect(mask, a, b):
        """a in the lanes of ``mask``, b elsewhere."""
        return tuple(a[j] if mask[j] else b[j] for j in range(A))

else:
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic, models, register_model

    VD = ir.VectorType(ir.DoubleType(), A)
    VI = ir.VectorType(ir.IntType(64), A)
    _I32 = ir.IntType(32)
    _ZERO = ir.Constant(VI, None)

    class Lanes(types.Type):
        """Four float64 lanes, an LLVM ``<4 x double>`` (kept in vector registers across loops)."""

        def __init__(self):
            super().__init__(name="f64x4")

    class LaneMask(types.Type):
        """A mask of four lanes, an LLVM ``<4 x i64>`` of all ones (set) or zeros: the form of a
        vector compare's result in the machine's registers (a ``<4 x i1>`` crossing a block is
        narrowed to 32-bit lanes and widened again at every use)."""

        def __init__(self):
            super().__init__(name="mask4")

    F4 = Lanes()
    M4 = LaneMask()

    @register_model(Lanes)
    class _LanesModel(models.PrimitiveModel):
        def __init__(self, dmm, fe_type):
            super().__init__(dmm, fe_type, VD)

    @register_model(LaneMask)
    class _MaskModel(models.PrimitiveModel):
        def __init__(self, dmm, fe_type):
            super().__init__(dmm, fe_type, VI)

    def _splat(builder, x, vt):
        v = ir.Constant(vt, ir.Undefined)
        for lane in range(A):
            v = builder.insert_element(v, x, ir.Constant(_I32, lane))
        return v

    def _item_pointer(context, builder, aryty, ary, inds):
        """A pointer to ``ary[inds]`` (``inds`` intp values, one an axis; no checks)."""
        arr = context.make_array(aryty)(context, builder, ary)
        shape, strides = cgutils.unpack_tuple(builder, arr.shape), cgutils.unpack_tuple(builder, arr.strides)
        return cgutils.get_item_pointer2(context, builder, data=arr.data, shape=shape, strides=strides,
                                         layout=aryty.layout, inds=inds, wraparound=False, boundscheck=False)

    @intrinsic
    def nonneg(typingctx, i):
        """The integer i, told to LLVM to be >= 0 (``llvm.assume``): numba's negative-index handling
        of the array accesses it indexes folds away. i must not be negative (an index inside the
        arrays)."""
        if not isinstance(i, types.Integer):
            return None

        def codegen(context, builder, sig, args):
            fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.VoidType(), [ir.IntType(1)]),
                                                "llvm.assume")
            builder.call(fn, [builder.icmp_signed(">=", args[0], ir.Constant(args[0].type, 0))])
            return args[0]
        return i(i), codegen

    @intrinsic
    def fixed(typingctx, arr, axis, n):
        """Tells LLVM that ``arr.shape[axis]`` is n (``llvm.assume``; axis a literal int, n a
        constant): the address arithmetic of the accesses to arr that follows multiplies by a
        constant, folded into shifts and addressing modes, instead of by a run-time extent. It
        must be so."""
        if not (isinstance(arr, types.Array) and isinstance(axis, types.IntegerLiteral)
                and isinstance(n, types.Integer) and 0 <= axis.literal_value < arr.ndim):
            return None

        def codegen(context, builder, sig, args):
            ary = context.make_array(sig.args[0])(context, builder, args[0])
            extent = cgutils.unpack_tuple(builder, ary.shape)[sig.args[1].literal_value]
            fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.VoidType(), [ir.IntType(1)]),
                                                "llvm.assume")
            n = context.cast(builder, args[2], sig.args[2], types.intp)
            builder.call(fn, [builder.icmp_signed("==", extent, n)])
            return context.get_dummy_value()
        return types.none(arr, axis, n), codegen

    def _first_action(context, builder, aryty, ary, idxty, idx):
        """A pointer to the first of the four actions of ``ary[idx]`` (``idx`` a tuple of ints)."""
        inds = [context.cast(builder, builder.extract_value(idx, d), idxty[d], types.intp)
                for d in range(aryty.ndim - 1)]
        inds.append(ir.Constant(context.get_value_type(types.intp), 0))
        return _item_pointer(context, builder, aryty, ary, inds)

    def _row_pointer(context, builder, aryty, ary, idxty, idx):
        """A ``<4 x double>*`` to the first of the four actions of ``ary[idx]``."""
        return builder.bitcast(_first_action(context, builder, aryty, ary, idxty, idx), VD.as_pointer())

    def _row_types(arr, idx):
        return (isinstance(arr, types.Array) and arr.dtype == types.float64 and arr.layout == "C"
                and isinstance(idx, types.BaseTuple) and len(idx) == arr.ndim - 1
                and all(isinstance(t, types.Integer) for t in idx))

    def _is_number(t):
        return isinstance(t, (types.Float, types.Integer))

    @intrinsic
    def vload(typingctx, arr, idx):
        """The four actions of ``arr[idx]`` (float64, C-contiguous, last axis of 4): one load."""
        if not _row_types(arr, idx):
            return None

        def codegen(context, builder, sig, args):
            return builder.load(_row_pointer(context, builder, sig.args[0], args[0], sig.args[1], args[1]), align=8)
        return F4(arr, idx), codegen

    @intrinsic
    def vgather(typingctx, values, k, cells, idx):
        """(values[k, cells[idx][lane]] for each lane): the four cells ``cells[idx]`` (int64,
        C-contiguous, last axis of 4; one load) looked up in row k of ``values`` (float64 2D,
        C-contiguous), four scalar loads, without bounds or negative-index checks (the cells
        are valid indices of the row)."""
        if not (isinstance(values, types.Array) and values.dtype == types.float64 and values.ndim == 2
                and values.layout == "C" and isinstance(k, types.Integer) and isinstance(cells, types.Array)
                and cells.dtype == types.int64 and cells.layout == "C" and isinstance(idx, types.BaseTuple)
                and len(idx) == cells.ndim - 1 and all(isinstance(t, types.Integer) for t in idx)):
            return None

        def codegen(context, builder, sig, args):
            vty, kty, cty, ity = sig.args
            zero = ir.Constant(context.get_value_type(types.intp), 0)
            row = _item_pointer(context, builder, vty, args[0], [context.cast(builder, args[1], kty, types.intp), zero])
            cptr = _first_action(context, builder, cty, args[2], ity, args[3])
            js = builder.load(builder.bitcast(cptr, VI.as_pointer()), align=8)
            v = ir.Constant(VD, ir.Undefined)
            for lane in range(A):
                j = builder.extract_element(js, ir.Constant(_I32, lane))
                v = builder.insert_element(v, builder.load(builder.gep(row, [j])), ir.Constant(_I32, lane))
            return v
        return F4(values, k, cells, idx), codegen

    @intrinsic
    def vstore(typingctx, arr, idx, v):
        """``arr[idx][:] = v`` (float64, C-contiguous, last axis of 4): one store."""
        if not (_row_types(arr, idx) and v == F4):
            return None

        def codegen(context, builder, sig, args):
            builder.store(args[2], _row_pointer(context, builder, sig.args[0], args[0], sig.args[1], args[1]), align=8)
            return context.get_dummy_value()
        return types.none(arr, idx, v), codegen

    #: 2^52 as a float and its bits: or-ed into an integer 0 <= i < 2^52, the float 2^52 + i
    _TWO52 = 4503599627370496.0
    _TWO52_BITS = 0x4330000000000000

    @intrinsic
    def vcount(typingctx, arr, idx):
        """The four ints of ``arr[idx]`` (int64, C-contiguous, last axis of 4; one load) as floats,
        exact for 0 <= i < 2^52 (counts and lengths): (2^52 + i) - 2^52, the bits of 2^52 + i
        being those of 2^52 or-ed with i (AVX2 has no vector int64-to-float conversion)."""
        if not (isinstance(arr, types.Array) and arr.dtype == types.int64 and arr.layout == "C"
                and isinstance(idx, types.BaseTuple) and len(idx) == arr.ndim - 1
                and all(isinstance(t, types.Integer) for t in idx)):
            return None

        def codegen(context, builder, sig, args):
            ptr = builder.bitcast(_first_action(context, builder, sig.args[0], args[0], sig.args[1], args[1]),
                                  VI.as_pointer())
            big = builder.or_(builder.load(ptr, align=8), ir.Constant(VI, [_TWO52_BITS] * A))
            return builder.fsub(builder.bitcast(big, VD), ir.Constant(VD, [_TWO52] * A))
        return F4(arr, idx), codegen

    @intrinsic
    def vpack(typingctx, a, b, c, d):
        """The vector (a, b, c, d) of numbers (as float64)."""
        if not all(_is_number(t) for t in (a, b, c, d)):
            return None

        def codegen(context, builder, sig, args):
            v = ir.Constant(VD, ir.Undefined)
            for lane in range(A):
                x = context.cast(builder, args[lane], sig.args[lane], types.float64)
                v = builder.insert_element(v, x, ir.Constant(_I32, lane))
            return v
        return F4(a, b, c, d), codegen

    @intrinsic
    def vsplat(typingctx, x):
        """The vector (x, x, x, x) (x a number, as float64)."""
        if not _is_number(x):
            return None

        def codegen(context, builder, sig, args):
            return _splat(builder, context.cast(builder, args[0], sig.args[0], types.float64), VD)
        return F4(x), codegen

    @intrinsic
    def vlane(typingctx, v, lane):
        """Lane ``lane`` of the vector v (a float)."""
        if not (v == F4 and isinstance(lane, types.Integer)):
            return None

        def codegen(context, builder, sig, args):
            return builder.extract_element(args[0], context.cast(builder, args[1], sig.args[1], types.int32))
        return types.float64(v, lane), codegen

    def _binary(op):
        def f(typingctx, x, y):
            if not (x == F4 and y == F4):
                return None

            def codegen(context, builder, sig, args):
                return getattr(builder, op)(args[0], args[1])
            return F4(x, y), codegen
        f.__name__ = f"v{op[1:]}"
        return intrinsic(f)

    vadd = _binary("fadd")
    vsub = _binary("fsub")
    vmul = _binary("fmul")
    vdiv = _binary("fdiv")

    def _unary(name):
        def f(typingctx, x):
            if x != F4:
                return None

            def codegen(context, builder, sig, args):
                fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(VD, [VD]), f"llvm.{name}.v4f64")
                return builder.call(fn, [args[0]])
            return F4(x), codegen
        f.__name__ = f"v{name}"
        return intrinsic(f)

    vsqrt = _unary("sqrt")  # IEEE square root, correctly rounded (as math.sqrt)
    vabs = _unary("fabs")

    def _compare(cmp, name):
        def f(typingctx, x, y):
            if not (x == F4 and y == F4):
                return None

            def codegen(context, builder, sig, args):
                if cmp == "!=":  # unordered: true for NaN, as Python's !=
                    return builder.sext(builder.fcmp_unordered(cmp, args[0], args[1]), VI)
                return builder.sext(builder.fcmp_ordered(cmp, args[0], args[1]), VI)
            return M4(x, y), codegen
        f.__name__ = name
        return intrinsic(f)

    vlt = _compare("<", "vlt")
    vge = _compare(">=", "vge")
    veq = _compare("==", "veq")
    vne = _compare("!=", "vne")

    def _word_types(arr, idx):
        return (isinstance(arr, types.Array) and arr.dtype == types.uint64 and arr.layout == "C"
                and isinstance(idx, types.BaseTuple) and len(idx) == arr.ndim - 1
                and all(isinstance(t, types.Integer) for t in idx))

    @intrinsic
    def wclear(typingctx, arr, idx, sets, sidx):
        """``arr[idx] &= ~sets[sidx]``: the four uint64 words (C-contiguous, last axis of 4) of
        ``arr[idx]`` without the bits of those of ``sets[sidx]`` (one load each, one store)."""
        if not (_word_types(arr, idx) and _word_types(sets, sidx)):
            return None

        def codegen(context, builder, sig, args):
            dst = builder.bitcast(_first_action(context, builder, sig.args[0], args[0], sig.args[1], args[1]),
                                  VI.as_pointer())
            src = builder.bitcast(_first_action(context, builder, sig.args[2], args[2], sig.args[3], args[3]),
                                  VI.as_pointer())
            words = builder.and_(builder.load(dst, align=8), builder.not_(builder.load(src, align=8)))
            builder.store(words, dst, align=8)
            return context.get_dummy_value()
        return types.none(arr, idx, sets, sidx), codegen

    @intrinsic
    def vbits(typingctx, arr, idx, bit):
        """The mask of the lanes whose word of ``arr[idx]`` (uint64, C-contiguous, last axis of 4;
        one load) has a bit of ``bit`` (an int) set."""
        if not (_word_types(arr, idx) and isinstance(bit, types.Integer)):
            return None

        def codegen(context, builder, sig, args):
            ptr = _first_action(context, builder, sig.args[0], args[0], sig.args[1], args[1])
            words = builder.load(builder.bitcast(ptr, VI.as_pointer()), align=8)
            b = _splat(builder, context.cast(builder, args[2], sig.args[2], types.uint64), VI)
            return builder.sext(builder.icmp_unsigned("!=", builder.and_(words, b), _ZERO), VI)
        return M4(arr, idx, bit), codegen

    @intrinsic
    def vand(typingctx, x, y):
        if not (x == M4 and y == M4):
            return None

        def codegen(context, builder, sig, args):
            return builder.and_(args[0], args[1])
        return M4(x, y), codegen

    @intrinsic
    def vandnot(typingctx, x, y):
        """x and not y."""
        if not (x == M4 and y == M4):
            return None

        def codegen(context, builder, sig, args):
            return builder.and_(args[0], builder.not_(args[1]))
        return M4(x, y), codegen

    def _lanes_set(cmp, bits, name):
        """The intrinsic ``name`` of a mask: whether its lanes' bits (lane a: bit a) compare
        ``cmp`` with ``bits``."""
        def f(typingctx, x):
            if x != M4:
                return None

            def codegen(context, builder, sig, args):
                lanes = builder.bitcast(builder.icmp_signed("<", args[0], _ZERO), ir.IntType(A))
                return builder.icmp_unsigned(cmp, lanes, ir.Constant(ir.IntType(A), bits))
            return types.boolean(x), codegen
        f.__name__ = name
        return intrinsic(f)

    vany = _lanes_set("!=", 0, "vany")  # whether any lane of the mask is set
    vall = _lanes_set("==", (1 << A) - 1, "vall")  # whether every lane of the mask is set

    @intrinsic
    def vselect(typingctx, mask, a, b):
        """a in the lanes of ``mask``, b elsewhere."""
        if not (mask == M4 and a == F4 and b == F4):
            return None

        def codegen(context, builder, sig, args):
            return builder.select(builder.icmp_signed("<", args[0], _ZERO), args[1], args[2])
        return F4(mask, a, b), codegen
