"""Compiled spatial algebra (Numba, allocation-free), shared by the dynamics and the fluid.

Vectors are angular-first [ω; v]. A link transform is kept as (R, p), ^{λ(i)}T_i: R maps child
to parent axes, p is the child origin in parent coordinates. Imports only NumPy and
hydroarm.jit (the joint transform, which reads the arm's joint model, is in
dynamics/kinematics_nb.py). ``out`` arguments are written in
place; no helper allocates.
"""

from __future__ import annotations

from numba.core import cgutils, types
from numba.core.imputils import impl_ret_borrowed
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

from hydroarm.jit import kernel, views


@kernel
def motion_to_child(R, p, m, out):
    """out = X m: a motion vector from parent to child coordinates."""
    w0, w1, w2 = m[0], m[1], m[2]
    u0 = m[3] + w1 * p[2] - w2 * p[1]
    u1 = m[4] + w2 * p[0] - w0 * p[2]
    u2 = m[5] + w0 * p[1] - w1 * p[0]
    for k in range(3):
        out[k] = R[0, k] * w0 + R[1, k] * w1 + R[2, k] * w2
        out[3 + k] = R[0, k] * u0 + R[1, k] * u1 + R[2, k] * u2


@kernel
def force_to_parent_add(R, p, f, out):
    """out += Xᵀ f: a force vector from child to parent coordinates, accumulated."""
    f0 = R[0, 0] * f[3] + R[0, 1] * f[4] + R[0, 2] * f[5]
    f1 = R[1, 0] * f[3] + R[1, 1] * f[4] + R[1, 2] * f[5]
    f2 = R[2, 0] * f[3] + R[2, 1] * f[4] + R[2, 2] * f[5]
    n0 = R[0, 0] * f[0] + R[0, 1] * f[1] + R[0, 2] * f[2]
    n1 = R[1, 0] * f[0] + R[1, 1] * f[1] + R[1, 2] * f[2]
    n2 = R[2, 0] * f[0] + R[2, 1] * f[1] + R[2, 2] * f[2]
    out[0] += n0 + p[1] * f2 - p[2] * f1
    out[1] += n1 + p[2] * f0 - p[0] * f2
    out[2] += n2 + p[0] * f1 - p[1] * f0
    out[3] += f0
    out[4] += f1
    out[5] += f2


@kernel
def crm_mul(v, m, out):
    """out = v ×m m (motion cross product)."""
    w0, w1, w2, u0, u1, u2 = v[0], v[1], v[2], v[3], v[4], v[5]
    a0, a1, a2, b0, b1, b2 = m[0], m[1], m[2], m[3], m[4], m[5]
    out[0] = w1 * a2 - w2 * a1
    out[1] = w2 * a0 - w0 * a2
    out[2] = w0 * a1 - w1 * a0
    out[3] = w1 * b2 - w2 * b1 + u1 * a2 - u2 * a1
    out[4] = w2 * b0 - w0 * b2 + u2 * a0 - u0 * a2
    out[5] = w0 * b1 - w1 * b0 + u0 * a1 - u1 * a0


@kernel
def crf_mul_add(v, f, out):
    """out += v ×* f (force cross product)."""
    w0, w1, w2, u0, u1, u2 = v[0], v[1], v[2], v[3], v[4], v[5]
    n0, n1, n2, f0, f1, f2 = f[0], f[1], f[2], f[3], f[4], f[5]
    out[0] += w1 * n2 - w2 * n1 + u1 * f2 - u2 * f1
    out[1] += w2 * n0 - w0 * n2 + u2 * f0 - u0 * f2
    out[2] += w0 * n1 - w1 * n0 + u0 * f1 - u1 * f0
    out[3] += w1 * f2 - w2 * f1
    out[4] += w2 * f0 - w0 * f2
    out[5] += w0 * f1 - w1 * f0


@kernel
def inertia_to_parent_add(R, p, I, out, S, T):
    """out += Xᵀ I X for a symmetric 6×6 (spatial or articulated inertia) in child
    coordinates, X the motion transform parent → child. S and T are (6, 6) scratch.

    With the blocks of I rotated into parent axes, A' = R I_aa Rᵀ, B' = R I_ab Rᵀ,
    C' = R I_bb Rᵀ, and P = [p]×:  Xᵀ I X = [[A' + P B'ᵀ - (B' + P C') P, B' + P C'],
    [(B' + P C')ᵀ, C']].
    """
    for b in range(3):
        br = 0 if b < 2 else 3
        bc = 0 if b == 0 else 3
        for r in range(3):
            for c in range(3):
                acc = 0.0
                for k in range(3):
                    acc += R[r, k] * I[br + k, bc + c]
                T[r, c] = acc
        for r in range(3):
            for c in range(3):
                acc = 0.0
                for k in range(3):
                    acc += T[r, k] * R[c, k]
                S[br + r, bc + c] = acc
    p0, p1, p2 = p[0], p[1], p[2]
    # TR = B' + P C' in T[0:3, 3:6]
    for c in range(3):
        x0, x1, x2 = S[3, 3 + c], S[4, 3 + c], S[5, 3 + c]
        T[0, 3 + c] = S[0, 3 + c] + p1 * x2 - p2 * x1
        T[1, 3 + c] = S[1, 3 + c] + p2 * x0 - p0 * x2
        T[2, 3 + c] = S[2, 3 + c] + p0 * x1 - p1 * x0
    # TL = A' + P B'ᵀ - TR P in T[3:6, 0:3]
    for c in range(3):
        y0, y1, y2 = S[c, 3], S[c, 4], S[c, 5]
        T[3, c] = S[0, c] + p1 * y2 - p2 * y1
        T[4, c] = S[1, c] + p2 * y0 - p0 * y2
        T[5, c] = S[2, c] + p0 * y1 - p1 * y0
    for r in range(3):
        z0, z1, z2 = T[r, 3], T[r, 4], T[r, 5]
        T[3 + r, 0] -= z1 * p2 - z2 * p1
        T[3 + r, 1] -= z2 * p0 - z0 * p2
        T[3 + r, 2] -= z0 * p1 - z1 * p0
    for r in range(3):
        for c in range(3):
            out[r, c] += T[3 + r, c]
            out[r, 3 + c] += T[r, 3 + c]
            out[3 + c, r] += T[r, 3 + c]
            out[3 + r, 3 + c] += S[3 + r, 3 + c]


@kernel
def world_pose_step(Rw, pw, R, p):
    """(Rw, pw) ← (Rw R, pw + Rw p): the child's world pose from the parent's and the joint
    transform (R, p). Row by row, in place."""
    for r in range(3):
        a0, a1, a2 = Rw[r, 0], Rw[r, 1], Rw[r, 2]
        pw[r] += a0 * p[0] + a1 * p[1] + a2 * p[2]
        for c in range(3):
            Rw[r, c] = a0 * R[0, c] + a1 * R[1, c] + a2 * R[2, c]


@intrinsic
def carve(typingctx, buf, offset, shape):
    """buf[offset : offset + prod(shape)] as a C-ordered array of ``shape`` (a tuple of ints)
    sharing the 1-D contiguous ``buf``'s memory (its meminfo and parent), in compiled code
    only. Lowered in place:
    no call, no C helper (``reshape`` costs ≈ 80 ns a view), no function returning an array
    (``as_strided`` is one, which a ``kernel`` may not call), and inside a ``kernel`` no
    reference count. Measured on 2026-12-21 (loaded 2-core VM): 20 views in a kernel cost
    nothing measurable; through ``jit`` functions, about 20-40 ns each."""
    if not (isinstance(buf, types.Array) and buf.ndim == 1 and buf.layout == "C"):
        return None
    if not (
        isinstance(shape, types.BaseTuple) and all(isinstance(t, types.Integer) for t in shape)
    ):
        return None
    ndim = len(shape)
    retty = types.Array(buf.dtype, ndim, "C", readonly=not buf.mutable)

    def codegen(context, builder, signature, args):
        bufv, off, shp = args
        src = make_array(buf)(context, builder, bufv)
        out = make_array(retty)(context, builder)
        itemsize = context.get_constant(types.intp, context.get_abi_sizeof(src.data.type.pointee))
        dims = [
            context.cast(builder, v, t, types.intp)
            for v, t in zip(cgutils.unpack_tuple(builder, shp, ndim), shape, strict=True)
        ]
        strides = [itemsize] * ndim
        for k in range(ndim - 2, -1, -1):
            strides[k] = builder.mul(strides[k + 1], dims[k + 1])
        data = builder.gep(src.data, [context.cast(builder, off, signature.args[1], types.intp)])
        populate_array(
            out, data=data, shape=dims, strides=strides, itemsize=itemsize, meminfo=src.meminfo,
            parent=src.parent,
        )  # fmt: skip
        return impl_ret_borrowed(context, builder, retty, out._getvalue())

    return retty(buf, offset, shape), codegen


@views
def view1(buf, o, r):
    """buf[o : o + r] as a view of the 1-D contiguous ``buf`` (see carve)."""
    return carve(buf, o, (r,))


@views
def view2(buf, o, r, c):
    """buf[o : o + r·c] as an (r, c) C-ordered view of the 1-D contiguous ``buf`` (see
    carve)."""
    return carve(buf, o, (r, c))


@views
def view3(buf, o, a, b, c):
    """buf[o : o + a·b·c] as an (a, b, c) C-ordered view (see carve)."""
    return carve(buf, o, (a, b, c))


@kernel
def rotate_to_child(R, x, out):
    """out = Rᵀ x for 3-vectors: a free vector from the parent's to the child's axes."""
    for k in range(3):
        out[k] = R[0, k] * x[0] + R[1, k] * x[1] + R[2, k] * x[2]
