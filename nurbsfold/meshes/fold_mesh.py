"""Polygon meshes for method (a): a folded 3D mesh and its planar twin (the paper's method (a)).

:class:`FoldMesh` holds the folded state ``vertices3d (n, 3)``, optionally the planar twin
``vertices2d (n, 2)`` with the same topology, and the faces (triangles and quads).  The
topology is derived once, vectorised: unique sorted ``edges (m, 2)``, the faces on each side of
every edge, boundary and interior edges, the hinges (edge plus one opposite vertex per side)
and one diagonal per quad (an edge and a diagonal fix a planar quad's shape, so they are the
distances an isometry must keep: :attr:`FoldMesh.bracing_edges`).

The constructor validates and names the index of what is wrong: a NaN coordinate, a 2D/3D count
mismatch, a face index out of range, a degenerate face (repeated index or area below 1e-12 of
its longest edge squared), a non-manifold edge (in more than two faces), two faces crossing an
edge in the same direction (inconsistent orientation), coincident vertices (closer than 1e-12 of
the mesh size).

:func:`read_obj` / :func:`write_obj` read and write Wavefront OBJ (``v`` and ``f`` records).

Examples
--------
>>> m = FoldMesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 1]], [[0, 1, 2, 3], [1, 4, 2]])
>>> m.edges.tolist()
[[0, 1], [0, 3], [1, 2], [1, 4], [2, 3], [2, 4]]
>>> m.interior_edges.tolist(), m.hinges.tolist()
([[1, 2]], [[2, 1, 4, 3]])
"""

from __future__ import annotations

import copy

from itertools import chain
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from ..errors import FileFormatError, InputError
from ..atomic import atomic_write

_DUPLICATE = 1e-12   # relative to the mesh size
_DEGENERATE = 1e-12  # 2 * area relative to the longest edge (or diagonal) squared


def _points(values, dim: int, what: str) -> np.ndarray:
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected an (n, {dim}) array of numbers") from None
    if arr.ndim != 2 or arr.shape[1] != dim or len(arr) == 0:
        raise InputError(f"{what}: expected an (n, {dim}) array, got shape {arr.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
    if bad.size:
        raise InputError(f"{what}: vertex {bad[0]} has a non-finite coordinate {arr[bad[0]].tolist()}")
    return arr


class FoldMesh:
    """A folded mesh and (optionally) its planar twin: same vertices by index, same faces.

    Parameters
    ----------
    vertices3d : (n, 3) array_like
        The folded state.
    faces : sequence of sequences of int
        Triangles and quads (vertex indices, consistently oriented).
    vertices2d : (n, 2) array_like, optional
        The planar twin (the flat pattern); :func:`~nurbsfold.methods.isometry.enforcement.flatten` makes one.

    Raises
    ------
    InputError
        On any validation failure; the message names the vertex, face or edge index.

    Examples
    --------
    Two quads folded along their shared edge, and the planar twin :func:`flatten` makes:

    >>> from nurbsfold import FoldMesh, InputError, flatten
    >>> m = FoldMesh([[0, 0, 0], [1, 0, 0], [1, 1, 1], [0, 1, 1], [0, 2, 0], [1, 2, 0]],
    ...              [[0, 1, 2, 3], [3, 2, 5, 4]])
    >>> m
    FoldMesh(6 vertices, 0 triangles, 2 quads, 7 edges, without planar twin)
    >>> m.interior_edges.tolist(), m.hinges.tolist(), len(m.bracing_edges)   # edges + a diagonal per quad
    ([[2, 3]], [[3, 2, 5, 0]], 9)
    >>> flatten(m).mesh
    FoldMesh(6 vertices, 0 triangles, 2 quads, 7 edges, with planar twin)
    >>> try:
    ...     FoldMesh([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]])
    ... except InputError as exc:
    ...     print(exc)
    vertices3d: face 0 [0, 1, 2] is degenerate (zero area)
    """

    def __init__(self, vertices3d, faces, vertices2d=None):
        self.vertices3d = _points(vertices3d, 3, "vertices3d")
        n = len(self.vertices3d)
        self.vertices2d = None if vertices2d is None else _points(vertices2d, 2, "vertices2d")
        if self.vertices2d is not None and len(self.vertices2d) != n:
            raise InputError(f"vertices2d has {len(self.vertices2d)} vertices but vertices3d has {n}: "
                             "the twins must have the same vertex count")
        self.faces = self._faces(faces, n)
        self._topology()
        for name, pts in (("vertices3d", self.vertices3d), ("vertices2d", self.vertices2d)):
            if pts is not None:
                self._check_geometry(name, pts)

    # --- construction -------------------------------------------------------------------------
    @staticmethod
    def _faces(faces, n: int) -> tuple[tuple[int, ...], ...]:
        fast = FoldMesh._faces_at_once(faces, n)
        if fast is not None:
            return fast
        out = []                                # one face at a time: the first bad one named
        for f, face in enumerate(faces):
            try:
                idx = tuple(int(i) for i in face)
            except (TypeError, ValueError):
                raise InputError(f"face {f}: expected a sequence of vertex indices, got {face!r}") from None
            if len(idx) not in (3, 4):
                raise InputError(f"face {f}: {len(idx)} vertices; only triangles and quads are supported")
            if min(idx) < 0 or max(idx) >= n:
                raise InputError(f"face {f}: vertex index out of range 0..{n - 1} in {list(idx)}")
            if len(set(idx)) != len(idx):
                raise InputError(f"face {f} is degenerate: repeated vertex in {list(idx)}")
            out.append(idx)
        if not out:
            raise InputError("the mesh has no faces")
        return tuple(out)

    @staticmethod
    def _faces_at_once(faces, n: int):
        """The faces as tuples, checked by arrays (ten times faster than face by face), or
        ``None`` when some face is bad or not a sequence of integers (the loop names it)."""
        if isinstance(faces, np.ndarray) and faces.ndim == 2:
            sizes, flat = np.full(len(faces), faces.shape[1]), faces.ravel()
        else:
            try:
                sizes = np.fromiter(map(len, faces), dtype=np.int64)
                flat = np.array(list(chain.from_iterable(faces)))
            except (TypeError, ValueError):
                return None
        if not len(sizes) or flat.dtype.kind not in "iu" or not np.all((sizes == 3) | (sizes == 4)):
            return None
        if flat.min() < 0 or flat.max() >= n:
            return None
        start = np.cumsum(sizes) - sizes
        for k in (3, 4):
            f = flat[start[sizes == k][:, None] + np.arange(k)]
            i, j = np.triu_indices(k, 1)
            if np.any(f[:, i] == f[:, j]):
                return None
        flat = flat.tolist()
        if np.all(sizes == sizes[0]):
            k = int(sizes[0])
            return tuple(zip(*(flat[c::k] for c in range(k))))
        return tuple(tuple(flat[a:a + k]) for a, k in zip(start.tolist(), sizes.tolist()))

    def _topology(self) -> None:
        sizes = np.array([len(f) for f in self.faces])
        self.triangle_ids = np.flatnonzero(sizes == 3)
        self.quad_ids = np.flatnonzero(sizes == 4)
        self.triangles = np.array([self.faces[i] for i in self.triangle_ids], dtype=np.int64).reshape(-1, 3)
        self.quads = np.array([self.faces[i] for i in self.quad_ids], dtype=np.int64).reshape(-1, 4)
        # half-edges a -> b, with their face and the next vertex after b in that face (opposite side)
        a, b, opp, fid = [], [], [], []
        for arr, ids in ((self.triangles, self.triangle_ids), (self.quads, self.quad_ids)):
            s = arr.shape[1]
            for k in range(s):
                a.append(arr[:, k]); b.append(arr[:, (k + 1) % s])
                opp.append(arr[:, (k + 2) % s]); fid.append(ids)
        a, b, opp, fid = (np.concatenate(v) for v in (a, b, opp, fid))
        n = len(self.vertices3d)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        keys, inverse, counts = np.unique(lo * n + hi, return_inverse=True, return_counts=True)
        if np.any(counts > 2):
            e = int(np.flatnonzero(counts > 2)[0])
            fs = sorted(fid[inverse == e].tolist())
            raise InputError(f"non-manifold edge ({keys[e] // n}, {keys[e] % n}) is in {counts[e]} faces {fs}")
        self.edges = np.stack([keys // n, keys % n], axis=1)
        order = np.argsort(inverse, kind="stable")
        first = np.searchsorted(inverse[order], np.arange(len(keys)))
        h1 = order[first]
        inner = counts == 2
        h2 = order[np.minimum(first + 1, len(order) - 1)]
        same = inner & (a[h1] == a[h2])
        if np.any(same):
            e = int(np.flatnonzero(same)[0])
            raise InputError(f"faces {fid[h1[e]]} and {fid[h2[e]]} cross edge {tuple(self.edges[e].tolist())} "
                             "in the same direction: inconsistent face orientation")
        self.edge_faces = np.stack([fid[h1], np.where(inner, fid[h2], -1)], axis=1)
        self.boundary_edges = self.edges[~inner]
        self.interior_edges = self.edges[inner]
        self.interior_edge_faces = self.edge_faces[inner]
        # hinge (i, j, k, l): the edge as the first face walks it, k after j there, l on the other side
        g1, g2 = h1[inner], h2[inner]
        self.hinges = np.stack([a[g1], b[g1], opp[g1], opp[g2]], axis=1)
        self.diagonals = self.quads[:, [0, 2]]

    def _check_geometry(self, name: str, pts: np.ndarray) -> None:
        size = self._size(pts)
        if size == 0:
            raise InputError(f"{name}: all vertices coincide")
        pairs = cKDTree(pts).query_pairs(_DUPLICATE * size, output_type="ndarray")
        if len(pairs):
            i, j = sorted(pairs[0].tolist())
            raise InputError(f"{name}: vertices {i} and {j} coincide (closer than {_DUPLICATE:g} of the mesh size)")
        for arr, ids, diag in ((self.triangles, self.triangle_ids, False), (self.quads, self.quad_ids, True)):
            if not len(arr):
                continue
            p = pts[arr]
            if pts.shape[1] == 2:
                p = np.concatenate([p, np.zeros(p.shape[:2] + (1,))], axis=2)
            if diag:
                u, v = p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]
                longest = np.maximum(np.sum(u * u, 1), np.sum(v * v, 1))
            else:
                u, v = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
                w = p[:, 2] - p[:, 1]
                longest = np.max([np.sum(u * u, 1), np.sum(v * v, 1), np.sum(w * w, 1)], axis=0)
            twice_area = np.linalg.norm(np.cross(u, v), axis=1)
            bad = np.flatnonzero(twice_area <= _DEGENERATE * longest)
            if bad.size:
                f = int(ids[bad[0]])
                raise InputError(f"{name}: face {f} {list(self.faces[f])} is degenerate (zero area)")

    @staticmethod
    def _size(pts: np.ndarray) -> float:
        return float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))

    # --- derived ------------------------------------------------------------------------------
    @property
    def n_vertices(self) -> int:
        return len(self.vertices3d)

    @property
    def size(self) -> float:
        """Diagonal of the 3D bounding box (the length unit of relative tolerances)."""
        return self._size(self.vertices3d)

    @property
    def bracing_edges(self) -> np.ndarray:
        """Edges plus one diagonal per quad: the distances that fix every face's planar shape."""
        return np.concatenate([self.edges, np.sort(self.diagonals, axis=1)])

    def with_vertices(self, vertices3d=None, vertices2d=None) -> "FoldMesh":
        """A copy with new coordinates (``None`` keeps the current ones); the coordinates are
        validated again, the faces and their topology (edges, hinges: read-only arrays) shared
        with this mesh, which checked them (a third of the time of a new mesh)."""
        out = copy.copy(self)
        out.vertices3d = self.vertices3d if vertices3d is None else _points(vertices3d, 3, "vertices3d")
        out.vertices2d = self.vertices2d if vertices2d is None else _points(vertices2d, 2, "vertices2d")
        n = len(self.vertices3d)
        for name in ("vertices3d", "vertices2d"):
            pts = getattr(out, name)
            if pts is not None and len(pts) != n:
                raise InputError(f"{name} has {len(pts)} vertices but the mesh has {n}: the faces index {n}")
            if pts is not None and pts is not getattr(self, name):
                out._check_geometry(name, pts)
        return out

    def __repr__(self) -> str:
        twin = "with" if self.vertices2d is not None else "without"
        return (f"FoldMesh({self.n_vertices} vertices, {len(self.triangles)} triangles, {len(self.quads)} quads, "
                f"{len(self.edges)} edges, {twin} planar twin)")

    @classmethod
    def from_obj(cls, path3d, path2d=None) -> "FoldMesh":
        """Read the folded mesh (and the planar twin, z ignored) from OBJ files with the same faces."""
        v3, faces = read_obj(path3d)
        v2 = None
        if path2d is not None:
            v2, faces2 = read_obj(path2d)
            if [tuple(f) for f in faces2] != [tuple(f) for f in faces]:
                k = next((k for k, (a, b) in enumerate(zip(faces, faces2)) if list(a) != list(b)),
                         min(len(faces), len(faces2)))
                what = (f"{len(faces2)} faces against {len(faces)}" if k == min(len(faces), len(faces2))
                        else f"face {k + 1} (counted from 1) is {[i + 1 for i in faces2[k]]} against "
                             f"{[i + 1 for i in faces[k]]}")
                raise InputError(f"{path2d}: the planar twin's faces differ from those of {path3d}: {what}")
            v2 = v2[:, :2]
        try:
            return cls(v3, faces, v2)
        except InputError as exc:
            # name the file (the twin's for its own coordinates); OBJ counts from 1, the mesh from 0
            where = path2d if path2d is not None and str(exc).startswith("vertices2d") else path3d
            raise InputError(f"{where}: {exc} (vertex and face indices counted from 0)") from None


# --- flattening and ordering helpers (vectorised) ---------------------------------------------
def conformal_map(v3: np.ndarray, tris: np.ndarray, normal_solver=None) -> np.ndarray:
    """Least-squares conformal map of triangles ``(t, 3)`` to the plane (Lévy et al. 2002), two far
    vertices pinned; exact up to a similarity on a developable mesh.  Returns ``(n, 2)``.

    ``normal_solver``: a class like :class:`nurbsfold.methods.isometry.sparse_solve.NormalSolver`
    for the normal equations (default: scipy's SuperLU)."""
    p0, p1, p2 = (v3[tris[:, k]] for k in range(3))
    e1, l1 = _unit_rows(p1 - p0)
    nrm = np.cross(e1, p2 - p0)
    e2 = np.cross(_unit_rows(nrm)[0], e1)
    q = np.stack([np.zeros((len(tris), 2)), np.stack([l1, np.zeros_like(l1)], 1),
                  np.stack([np.sum((p2 - p0) * e1, 1), np.sum((p2 - p0) * e2, 1)], 1)], 1)
    area2 = q[:, 1, 0] * q[:, 2, 1] - q[:, 1, 1] * q[:, 2, 0]
    # gradient of the hat function of corner k: perp(q[k+2] - q[k+1]) / (2A), perp(a, b) = (-b, a)
    d = q[:, [2, 0, 1]] - q[:, [1, 2, 0]]
    gx, gy = -d[..., 1], d[..., 0]
    s = 1.0 / np.sqrt(area2)[:, None]
    n, t = len(v3), len(tris)
    rows = np.repeat(np.arange(2 * t), 6)
    cu, cv = 2 * tris, 2 * tris + 1
    # Cauchy–Riemann: du/dx - dv/dy = 0, du/dy + dv/dx = 0
    cols = np.concatenate([np.concatenate([cu, cv], 1), np.concatenate([cu, cv], 1)], 1).reshape(-1)
    vals = np.concatenate([np.concatenate([gx * s, -gy * s], 1), np.concatenate([gy * s, gx * s], 1)], 1).reshape(-1)
    M = sp.csr_matrix((vals, (rows, cols)), shape=(2 * t, 2 * n))
    a = int(np.argmax(np.linalg.norm(v3 - v3[0], axis=1)))
    b = int(np.argmax(np.linalg.norm(v3 - v3[a], axis=1)))
    pinned = np.array([2 * a, 2 * a + 1, 2 * b, 2 * b + 1])
    values = np.array([0.0, 0.0, np.linalg.norm(v3[b] - v3[a]), 0.0])
    free = np.setdiff1d(np.arange(2 * n), pinned)
    Mf = M[:, free]
    rhs = -(M[:, pinned] @ values)
    z = np.zeros(2 * n)
    z[pinned] = values
    if normal_solver is None:
        lu = spla.splu((Mf.T @ Mf).tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})
        z[free] = lu.solve(Mf.T @ rhs)
    else:
        normal = normal_solver(Mf, np.repeat(v3, 2, axis=0)[free])
        normal.assemble(Mf)
        normal.factor(0.0)
        z[free] = normal.solve(Mf.T @ rhs)
    return z.reshape(n, 2)


def _unit_rows(v):
    n = np.linalg.norm(v, axis=1)
    return v / n[:, None], n


_IGNORED = {"vt", "vn", "vp", "l", "p", "o", "g", "s", "mtllib", "usemtl", "cstype", "deg", "bmat", "step",
            "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con", "mg", "lod",
            "usemap", "maplib", "shadow_obj", "trace_obj", "ctech", "stech", "bevel", "c_interp", "d_interp"}


def read_obj(path) -> tuple[np.ndarray, list[list[int]]]:
    """Read the vertices and faces of a Wavefront OBJ file.

    Accepts ``v x y z [w]`` and ``f`` records whose indices are ``a``, ``a/b``, ``a//c`` or
    ``a/b/c``, 1-based or negative (relative to the vertices read so far); comments and other OBJ
    records (``vt``, ``vn``, ``g``, ``o``, ``s``, ``usemtl`` ...) are skipped.

    Returns
    -------
    vertices : (n, 3) ndarray
    faces : list of lists of int
        0-based vertex indices.

    Raises
    ------
    FileFormatError
        If the file cannot be read or a line is not OBJ (the message names the line number).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from nurbsfold import read_obj
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = Path(tmp) / "quad.obj"
    ...     _ = path.write_text("# a unit square\\nv 0 0 0\\nv 1 0 0\\nv 1 1 0\\nv 0 1 0\\nvt 0 0\\nf 1/1 2 3 -1\\n")
    ...     vertices, faces = read_obj(path)
    >>> vertices.shape, faces
    ((4, 3), [[0, 1, 2, 3]])
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise FileFormatError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from exc
    verts: list[list[float]] = []
    faces: list[list[int]] = []
    lines: list[int] = []
    for no, line_bytes in enumerate(raw.splitlines(), start=1):
        try:
            line = line_bytes.decode("utf-8").split("#", 1)[0].strip()
        except UnicodeDecodeError:
            raise FileFormatError(f"{path}: line {no}: not text (binary data?)") from None
        if not line:
            continue
        key, *rest = line.split()
        if key == "v":
            try:
                xyz = [float(t) for t in rest[:3]]
            except ValueError:
                xyz = []
            if len(xyz) != 3 or len(rest) > 4 or not np.all(np.isfinite(xyz)):
                raise FileFormatError(f"{path}: line {no}: 'v' needs three finite numbers, got {line!r}")
            verts.append(xyz)
        elif key == "f":
            try:
                idx = [int(t.split("/", 1)[0]) for t in rest]
            except ValueError:
                raise FileFormatError(f"{path}: line {no}: bad face indices in {line!r}") from None
            if len(idx) < 3 or 0 in idx:
                raise FileFormatError(f"{path}: line {no}: a face needs three or more non-zero indices: {line!r}")
            idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
            if min(idx) < 0:
                raise FileFormatError(f"{path}: line {no}: negative index before the first vertex: {line!r}")
            faces.append(idx)
            lines.append(no)
        elif key not in _IGNORED:
            raise FileFormatError(f"{path}: line {no}: not an OBJ record: {line[:60]!r}")
    if not verts:
        raise FileFormatError(f"{path}: no vertices ('v' records)")
    for face, no in zip(faces, lines):
        if max(face) >= len(verts):
            raise FileFormatError(f"{path}: line {no}: vertex index {max(face) + 1} beyond the {len(verts)} vertices")
    return np.array(verts, dtype=float), faces


def write_obj(path, vertices, faces, comment: str | None = None) -> None:
    """Write vertices ``(n, 3)`` or ``(n, 2)`` (z = 0) and faces to an OBJ file, atomically.

    Coordinates are written with 17 significant digits, so :func:`read_obj` gives them back
    exactly.

    Raises
    ------
    InputError
        If ``vertices`` is not an (n, 2) or (n, 3) array.
    ExportError
        If the file cannot be written (nothing is left behind).

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from pathlib import Path
    >>> from nurbsfold import read_obj, write_obj
    >>> v = np.array([[0.0, 0.0], [1.0, 0.0], [0.1, np.sqrt(2)]])        # 2D: written with z = 0
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     write_obj(Path(tmp) / "tri.obj", v, [[0, 1, 2]], comment="one triangle")
    ...     text = (Path(tmp) / "tri.obj").read_text()
    ...     back, faces = read_obj(Path(tmp) / "tri.obj")
    >>> text.splitlines()[0], text.splitlines()[-1]
    ('# one triangle', 'f 1 2 3')
    >>> bool(np.array_equal(back[:, :2], v)), faces          # the coordinates come back exactly
    (True, [[0, 1, 2]])
    """
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] not in (2, 3):
        raise InputError(f"vertices: expected an (n, 2) or (n, 3) array, got shape {v.shape}")
    if v.shape[1] == 2:
        v = np.concatenate([v, np.zeros((len(v), 1))], axis=1)
    with atomic_write(path) as fh:
        if comment:
            fh.writelines(f"# {c}\n" for c in comment.splitlines())
        fh.write("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in v.tolist()))
        fh.write("".join("f " + " ".join(str(int(i) + 1) for i in face) + "\n" for face in faces))
