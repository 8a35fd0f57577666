"""Certificate files that make the kernel work hard inside its documented limits (issue 19's hostile review),
rebuilt from their description: big entries, a big-entry rank, a large dense indefinite Q, large direct-route
loops (valid and indefinite), and a valid certificate padded with empty lists in ``provenance``.

``python benchmarks/kernel_attacks.py DIR`` writes them; ``benchmarks/test_kernel_work_bench.py`` times
``workbench verify`` on each (goal: under 10 s, exit 0, 1 or 2 as the file deserves).
"""
from __future__ import annotations

import json
import random
import sys
from pathlib import Path

FORMAT = "passivity-workbench/certificate/v1"


def _big(rng: random.Random, bits: int) -> str:
    """A rational with a numerator and a denominator of about ``bits`` bits."""
    num = rng.getrandbits(bits) * rng.choice((-1, 1))
    den = rng.getrandbits(bits) | 1 | (1 << (bits - 1))
    return f"{num}/{den}"


def _mat(rows):
    return [[str(x) for x in r] for r in rows]


def big_entry_observer(n: int, bits: int, seed: int = 1) -> dict:
    """An observer certificate whose every matrix has ``bits``-bit entries: P symmetric and indefinite, Q computed
    from it indefinite too, so that no fast proof applies and every claim must be decided exactly."""
    rng = random.Random(seed)
    a = [[_big(rng, bits) for _ in range(n)] for _ in range(n)]
    p = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            p[i][j] = p[j][i] = _big(rng, bits)
    return {"format": FORMAT, "design": "observer-basic", "status": "verified",
            "system": {"form": "lure", "A": a, "G": [[_big(rng, bits)] for _ in range(n)],
                       "H": [[_big(rng, bits) for _ in range(n)]], "C": [[_big(rng, bits) for _ in range(n)]]},
            "witness": {"P": p, "L": [[_big(rng, bits)] for _ in range(n)]}}


def big_rank(n: int = 12, bits: int = 4096, seed: int = 2) -> dict:
    """A 12 x 12 G with 4096-bit entries (its rank decides the claim ``G full column rank``)."""
    rng = random.Random(seed)
    g = [[_big(rng, bits) for _ in range(n)] for _ in range(n)]
    eye = [[1 if i == j else 0 for j in range(n)] for i in range(n)]
    return {"format": FORMAT, "design": "observer-basic", "status": "verified",
            "system": {"form": "lure", "A": _mat([[-1 if i == j else 0 for j in range(n)] for i in range(n)]),
                       "G": g, "H": g and [[g[j][i] for j in range(n)] for i in range(n)], "C": _mat(eye)},
            "witness": {"P": _mat(eye), "L": _mat([[0] * n for _ in range(n)])}}


def dense_indefinite_q(n: int = 512, seed: int = 3) -> dict:
    """P = I, L = 0 and a dense A with small integers: Q = -(A + A^T) is dense and indefinite."""
    rng = random.Random(seed)
    a = [[rng.randint(-3, 3) for _ in range(n)] for _ in range(n)]
    eye = [[1 if i == j else 0 for j in range(n)] for i in range(n)]
    return {"format": FORMAT, "design": "observer-basic", "status": "verified",
            "system": {"form": "lure", "A": _mat(a), "G": _mat([[1 if i == 0 else 0] for i in range(n)]),
                       "H": _mat([[1 if j == 0 else 0 for j in range(n)]]), "C": _mat([[1] * n])},
            "witness": {"P": _mat(eye), "L": _mat([[0] for _ in range(n)])}}


def direct_loop(n: int, *, indefinite: bool = False, seed: int = 4) -> dict:
    """A true direct-route certificate at n states (Pcl is 2n x 2n and dense): A = -I, B = 0, M = L = K = 0,
    G = e1, H = G^T P with P = R R^T + n I dense (R integers in [-2, 2]), Pcl = [[2P, -P], [-P, P]] (57), so that
    G_cl^T Pcl = H_cl and Qcl = 2 Pcl > 0.  ``indefinite``: P's last diagonal entry made negative, so Pcl is not
    positive definite (and the certificate is false)."""
    rng = random.Random(seed)
    r = [[rng.randint(-2, 2) for _ in range(n)] for _ in range(n)]
    p = [[sum(r[i][k] * r[j][k] for k in range(n)) + (n if i == j else 0) for j in range(n)] for i in range(n)]
    if indefinite:
        p[n - 1][n - 1] = -p[n - 1][n - 1]
    pcl = [[2 * x for x in row] + [-x for x in row] for row in p] + [[-x for x in row] + list(row) for row in p]
    zero = [[0] * n for _ in range(n)]
    return {"format": FORMAT, "design": "closed-loop", "status": "verified",
            "system": {"form": "lcs", "A": _mat([[-1 if i == j else 0 for j in range(n)] for i in range(n)]),
                       "B": _mat([[0] for _ in range(n)]), "C": _mat([[1 if j == 0 else 0 for j in range(n)]]),
                       "G": _mat([[1 if i == 0 else 0] for i in range(n)]), "H": _mat([p[0]]),
                       "E": [["0"]], "F": [["0"]]},
            "witness": {"route": "direct", "M": _mat([[0] * n]), "L": _mat([[0] for _ in range(n)]), "K": [["0"]],
                        "Pcl": _mat(pcl)}}


def padded_provenance(mib: int = 64) -> dict:
    """Section 6's paper witness with ``mib`` MiB of empty lists in ``provenance``."""
    cert = json.loads((Path(__file__).resolve().parents[1] / "workbench" / "examples" /
                       "section6.paper-witness.cert.json").read_text())
    cert["provenance"] = {"pad": [[] for _ in range(mib * 2 ** 20 // 3)]}       # "[]," is 3 bytes
    return cert


CASES = {
    "big-entries-n16-1024bit": lambda: big_entry_observer(16, 1024),
    "big-entries-n12-4096bit": lambda: big_entry_observer(12, 4096),
    "rank-12x12-4096bit": big_rank,
    "dense-indefinite-Q-n512": dense_indefinite_q,
    "direct-n400": lambda: direct_loop(400),
    "direct-n512": lambda: direct_loop(512),
    "direct-n512-indefinite": lambda: direct_loop(512, indefinite=True),
    "padded-provenance-64MiB": padded_provenance,
}


def write_cases(folder: Path) -> dict[str, Path]:
    """Write every case to ``folder`` (once) and return the paths."""
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for name, build in CASES.items():
        path = folder / f"{name}.json"
        if not path.exists():
            path.write_text(json.dumps(build(), separators=(",", ":")))
        out[name] = path
    return out


if __name__ == "__main__":
    for name, path in write_cases(Path(sys.argv[1] if len(sys.argv) > 1 else "out/kernel-attacks")).items():
        print(f"{name}: {path} ({path.stat().st_size / 2 ** 20:.1f} MiB)")
