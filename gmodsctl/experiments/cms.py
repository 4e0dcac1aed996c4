"""The CMS evaluation of §4.4, driven by specs/cms.gmods and vectorised across runs.

Setup (§4.4.1): the model's 50 reviewers (Tables 4.1/4.2), 40 accepted papers, paper
quality uniform in [45, 55], paper type uniform over poster/short/full (the thesis does
not give the mix), three distinct reviewers per paper, review quality from each
reviewer's final load (the model's Reviewer goodness: Eq. 4.22, which with review ability
1 - section 4.4.3 - is Eq. 4.17), review score by Eq. 4.18, the top 40 by mean score
accepted.

Nothing is hand-coded: the workload PMF (its `sum` kept incrementally), the table and the
Reviewer goodness are evaluated from the model's AST by the vectorised evaluator over
(runs x reviewers) arrays; the OMACS goodness of random / round robin / greedy is the
model's rcf (Eq. 4.19).
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np

from gmodsctl._dataclass import dataclass
from gmodsctl.allocate.base import TIE
from gmodsctl.czm.goodness import rcf
from gmodsctl.czm.scoring import cacheable_sums
from gmodsctl.czm.vector import VecEnv, checked, evaluate_vec
from gmodsctl.model import Model
from gmodsctl.parse import parse_model_file

KINDS = np.array(["poster", "short", "full"])
METRICS = ("score_difference", "set_commonality", "review_quality")
SECTIONS = {"4.4.3": ("random", "round-robin", "attributes-greedy", "attributes-enhanced"),
            "4.4.4": ("random", "round-robin", "greedy", "attributes-greedy",
                      "attributes-enhanced")}
ACCEPTED = 40
REVIEWS = 3
QUALITY = (45.0, 55.0)


def model_path() -> Path:
    here = Path(__file__).resolve()
    for base in (here.parent.parent.parent, Path.cwd()):
        p = base / "specs" / "cms.gmods"
        if p.is_file():
            return p
    raise FileNotFoundError("specs/cms.gmods")


def model_hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16]


@dataclass
class Setup:
    model: Model
    names: list[str]
    review: np.ndarray
    stress: np.ndarray
    incentive: np.ndarray
    rcf: np.ndarray

    @classmethod
    def load(cls, section: str, path: Path | None = None) -> Setup:
        m = parse_model_file(path or model_path())
        role = m.role_index["Reviewer"]
        agents = [a for a in m.agents if "review" in m.agent_possesses(a)]
        pos = [m.agent_possesses(a) for a in agents]
        has = [m.agent_has(a) for a in agents]
        review = np.array([p["review"] for p in pos], dtype=float)
        if section == "4.4.3":  # Table 4.1: equally capable reviewers
            review = np.ones_like(review)
        r = np.array([rcf(role, {"review": x}) for x in review])
        return cls(m, [a.name for a in agents], review,
                   np.array([h["stress"] for h in has], dtype=float),
                   np.array([h["incentive"] for h in has], dtype=float), r)


class Evaluator:
    """The Reviewer goodness over (runs, reviewers) arrays, from the model."""

    def __init__(self, setup: Setup, runs: int) -> None:
        m = setup.model
        self.m = m
        self.role = m.role_index["Reviewer"]
        self.pmf = m.pmf_index[self.role.uses[0]]
        (self.sum_node,) = list(cacheable_sums(self.pmf.body))
        self.runs, self.n = runs, len(setup.names)
        # (runs, reviewers) by broadcasting: attributes per reviewer, goal keys per run
        self.agent = {"review": setup.review[None, :], "stress": setup.stress[None, :],
                      "incentive": setup.incentive[None, :]}
        self.spec = np.full(1, "ReviewPaper")   # broadcasts to any shape

    def increment(self, kinds: np.ndarray) -> np.ndarray:
        """The `sum` body for one new assignment each: paper_workload[a.goal.type] (the
        incremental PMF sum), evaluated from the model with the bound assignment's goal."""
        body = _bind(self.sum_node.body, self.sum_node.var)
        env = VecEnv(self.m, np.shape(kinds), agent={}, goal={"type": np.asarray(kinds)},
                     spec=self.spec)
        out: np.ndarray = np.broadcast_to(checked(evaluate_vec(body, env)), np.shape(kinds))
        return out

    def goodness(self, sums: np.ndarray, kinds: np.ndarray) -> np.ndarray:
        """goodness(Reviewer, agent, a paper of kind ``kinds``, current assignments);
        ``kinds`` per run (shape (runs,)) or per run and reviewer."""
        shape = (self.runs, self.n)
        goal_type = kinds[:, None] if np.ndim(kinds) == 1 else kinds
        env = VecEnv(self.m, shape, agent=self.agent, goal={"type": goal_type},
                     spec=self.spec, role_contains=dict(self.role.contains),
                     sums={id(self.sum_node): sums})
        workload = checked(evaluate_vec(self.pmf.body, env))
        env.agent = {**self.agent, self.pmf.moderates: workload}
        assert self.role.goodness is not None
        out: np.ndarray = np.broadcast_to(checked(evaluate_vec(self.role.goodness, env)),
                                          shape)
        return out

    def current_at(self, sums: np.ndarray, count: np.ndarray, last: np.ndarray,
                   pick: np.ndarray) -> np.ndarray:
        """:meth:`current` for one reviewer per run (the one just picked): the others'
        state did not change."""
        rows = np.arange(self.runs)
        c, lk, sm = count[rows, pick], last[rows, pick], sums[rows, pick]
        kind = np.where(c > 0, lk, KINDS[0])
        excl = sm - np.where(c > 0, self.increment(kind), 0.0)
        per = {k: v[0, pick] for k, v in self.agent.items()}
        env = VecEnv(self.m, self.runs, agent=per, goal={"type": kind},
                     spec=self.spec, role_contains=dict(self.role.contains),
                     sums={id(self.sum_node): excl})
        workload = checked(evaluate_vec(self.pmf.body, env))
        env.agent = {**per, self.pmf.moderates: workload}
        assert self.role.goodness is not None
        out: np.ndarray = checked(evaluate_vec(self.role.goodness, env))
        return out

    def current(self, sums: np.ndarray, count: np.ndarray, last: np.ndarray) -> np.ndarray:
        """The quality each reviewer's current reviews have: goodness scored for its last
        paper with the others (the PMF adds the last paper back)."""
        kind = np.where(count > 0, last, KINDS[0])
        excl = sums - np.where(count > 0, self.increment(kind), 0.0)
        return self.goodness(excl, kind)


def _bind(e: Any, var: str) -> Any:
    """The sum body with ``var.goal.k`` read as ``goal.k`` (one assignment per element)."""
    from dataclasses import replace

    from gmodsctl.model import expr as E

    if isinstance(e, E.Ref) and e.path[0] == var:
        return replace(e, path=e.path[1:])
    kids = E.children(e)
    if not kids:
        return e
    match e:
        case E.Index(key=k):
            return replace(e, key=_bind(k, var))
        case E.Default(expr=x, default=d):
            return replace(e, expr=_bind(x, var), default=_bind(d, var))
        case E.Neg(operand=o) | E.Not(operand=o):
            return replace(e, operand=_bind(o, var))
        case E.Binary(left=a, right=b):
            return replace(e, left=_bind(a, var), right=_bind(b, var))
        case E.Call(args=args):
            return replace(e, args=tuple(_bind(a, var) for a in args))
        case E.If(cond=c, then=t, orelse=o):
            return replace(e, cond=_bind(c, var), then=_bind(t, var), orelse=_bind(o, var))
    return e


def parse_mix(text: str) -> tuple[float, float, float] | None:
    """``poster:short:full`` weights (``1:1:1`` is the uniform mix, None)."""
    parts = text.split(":")
    try:
        w = tuple(float(x) for x in parts)
    except ValueError:
        raise ValueError(f"--paper-mix takes POSTER:SHORT:FULL weights, not {text!r}") from None
    if len(w) != 3 or min(w) < 0 or sum(w) <= 0:
        raise ValueError(f"--paper-mix takes three weights >= 0, not all 0; got {text!r}")
    if w[0] == w[1] == w[2]:
        return None
    total = sum(w)
    return (w[0] / total, w[1] / total, w[2] / total)


def run_chunk(section: str, papers: int, algorithm: str, runs: int, seed: int,
              setup: Setup | None = None, detail: dict[str, Any] | None = None,
              mix: tuple[float, float, float] | None = None
              ) -> dict[str, tuple[int, float, float]]:
    """One batch of runs: metric -> (count, sum, sum of squares). ``detail``, when given,
    receives the runs' paper kinds, reviewers, final review qualities and tie orders (tests).
    ``mix``: the poster/short/full probabilities (None: uniform, the first reading).
    The random draws come in a fixed order (qualities, kinds, tie order, the picks' own
    draws, score noise), so a seed gives the same runs whatever the algorithm reads."""
    setup = setup or Setup.load(section)
    rng = np.random.default_rng(seed)
    ev = Evaluator(setup, runs)
    quality = rng.uniform(*QUALITY, size=(runs, papers))
    if mix is None:
        kinds = KINDS[rng.integers(0, 3, size=(runs, papers))]
    else:
        kinds = KINDS[rng.choice(3, size=(runs, papers), p=np.array(mix))]
    order_rank = np.argsort(rng.random((runs, ev.n)), axis=1).argsort(axis=1)  # tie order
    neg_rank = -order_rank   # _pick prefers the highest of these among tied keys
    load = _Load.empty(ev, runs, kinds.dtype, algorithm == "attributes-enhanced")
    capable = (setup.rcf > 0)[None, :]
    reviewers = np.zeros((runs, papers, REVIEWS), dtype=int)
    for i in range(papers):
        k = kinds[:, i]
        taken = np.zeros((runs, ev.n), dtype=bool)
        inc = ev.increment(k)
        for j in range(REVIEWS):
            key = _choice_key(algorithm, rng, setup, ev, load, k, order_rank)
            pick = _pick(np.where(~taken & capable, key, -np.inf), neg_rank)
            reviewers[:, i, j] = pick
            taken[np.arange(runs), pick] = True
            load.take(ev, pick, inc, k)
    # review quality from each reviewer's final load (Eq. 4.17 / 4.22, as a percentage)
    q_final = 100 * ev.current(load.sums, load.count, load.last_kind)
    if detail is not None:
        detail.update(kinds=kinds, reviewers=reviewers, quality=q_final, names=setup.names,
                      order=order_rank)
    return _metrics(rng, quality, q_final, reviewers)


@dataclass
class _Load:
    """Each run's reviewers' PMF sums, review counts and last paper kind; for
    attributes-enhanced also the quality of each reviewer's current reviews, kept up to
    date for the one reviewer per run that each pick changes."""

    sums: np.ndarray
    count: np.ndarray
    last_kind: np.ndarray
    g_old: np.ndarray | None

    @staticmethod
    def empty(ev: Evaluator, runs: int, kind_dtype: Any, keep_quality: bool) -> _Load:
        sums, count = np.zeros((runs, ev.n)), np.zeros((runs, ev.n))
        last_kind = np.full((runs, ev.n), "", dtype=kind_dtype)
        g_old = np.array(ev.current(sums, count, last_kind)) if keep_quality else None
        return _Load(sums, count, last_kind, g_old)

    def take(self, ev: Evaluator, pick: np.ndarray, inc: Any, k: np.ndarray) -> None:
        rows = np.arange(len(pick))
        self.sums[rows, pick] += inc
        self.count[rows, pick] += 1
        self.last_kind[rows, pick] = k
        if self.g_old is not None:
            self.g_old[rows, pick] = ev.current_at(self.sums, self.count, self.last_kind, pick)


def _choice_key(algorithm: str, rng: np.random.Generator, setup: Setup, ev: Evaluator,
                load: _Load, k: np.ndarray, order_rank: np.ndarray) -> np.ndarray:
    """Each run's preference over reviewers for the next review (the highest wins): the five
    algorithms of appendix D, vectorised over runs (bound to ``allocate/`` by
    tests/experiments/test_cms_binding.py)."""
    if algorithm == "random":
        key = rng.random(load.count.shape)
    elif algorithm == "round-robin":
        return np.asarray(-(load.count * ev.n + order_rank))
    elif algorithm == "greedy":  # Eq. 4.21 with n + 1
        key = setup.rcf[None, :] / (load.count + 1)
    else:
        g_new = ev.goodness(load.sums, k)
        if algorithm == "attributes-greedy":
            key = g_new
        else:  # attributes-enhanced, Eq. 4.20 as the marginal contribution
            assert load.g_old is not None
            key = g_new * (load.count + 1) - np.where(load.count > 0,
                                                      load.g_old * load.count, 0.0)
    return np.asarray(key)


def _pick(key: np.ndarray, neg_rank: np.ndarray) -> np.ndarray:
    """Per run, the reviewer first in the run's seeded order among those whose key is
    within ``TIE`` of the best - the rule of ``allocate.base.best_by``: the best key, then
    among the keys within ``TIE`` of it the lowest rank (``neg_rank`` is minus the rank)."""
    top = key.max(axis=1, keepdims=True)
    top -= TIE
    return np.asarray(np.argmax(np.where(key >= top, neg_rank, _NOT_TIED), axis=1))


_NOT_TIED = np.iinfo(np.int64).min


def _metrics(rng: np.random.Generator, quality: np.ndarray, q_final: np.ndarray,
             reviewers: np.ndarray) -> dict[str, tuple[int, float, float]]:
    """Scores (Eq. 4.18), the accepted set against the ideal set: score difference, set
    commonality and mean review quality, as (count, sum, sum of squares)."""
    runs, papers, _ = reviewers.shape
    qr = np.take_along_axis(q_final, reviewers.reshape(runs, -1), axis=1).reshape(
        runs, papers, REVIEWS)
    half = (100 - qr) / 2
    scores = quality[:, :, None] + rng.uniform(-1, 1, size=qr.shape) * half  # Eq. 4.18
    mean = scores.mean(axis=2)
    accepted = np.argsort(-mean, axis=1)[:, :ACCEPTED]
    ideal = np.argsort(-quality, axis=1)[:, :ACCEPTED]
    acc_q = np.take_along_axis(quality, accepted, axis=1).sum(axis=1)
    ideal_q = np.take_along_axis(quality, ideal, axis=1).sum(axis=1)
    common = np.array([len(set(a) & set(b)) for a, b in zip(accepted.tolist(), ideal.tolist(),
                                                             strict=True)]) / ACCEPTED * 100
    values = {"score_difference": ideal_q - acc_q, "set_commonality": common,
              "review_quality": qr.reshape(runs, -1).mean(axis=1)}
    return {k: (runs, float(v.sum()), float((v * v).sum())) for k, v in values.items()}


def chunk_seed(seed: int, section: str, papers: int, algorithm: str, chunk: int) -> int:
    """Every (section, papers, algorithm, chunk) has its own stream, so results do not
    depend on how many workers share the work."""
    h = hashlib.sha256(f"{seed}/{section}/{papers}/{algorithm}/{chunk}".encode()).digest()
    return int.from_bytes(h[:8], "little")
