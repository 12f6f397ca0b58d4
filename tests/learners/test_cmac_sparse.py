"""The sparse world model (successor rows and a predecessor pool, grown on demand) equals a
dense one bit for bit on a recorded stream of a real game.

The reference below is the paper's appendix written plainly over dense arrays (counts
C_ij^k(a) and reward sums indexed by the successor cell, predecessor lists, "Our Prioritized
Sweeping" with the non-pessimistic Q-update), sharing only the priority queue's functions with the
kernels (ties in the queue must break alike for the sweeps to match). The sparse model starts
with lists of 2 entries, so the stream makes it grow many times."""

import math

import numpy as np
import pytest

from learners import _sweep as SW
from learners import _world_model as WM
from learners.filters import make_filters
from orchestration.config import compose
from soccer import Match, Opponent


class Dense:
    """A dense CMAC world model and Our Prioritized Sweeping (paper appendix), in plain Python."""

    def __init__(self, z, C, lp):
        A = 4
        self.lp = lp
        self.Q, self.V, self.Delta = np.zeros((z, C, A)), np.zeros((z, C)), np.zeros((z, C))
        self.n_ia, self.n_iaj, self.r_iaj = np.zeros((z, C, A)), np.zeros((z, C, A, C)), np.zeros((z, C, A, C))
        self.succ = [[[[] for _ in range(A)] for _ in range(C)] for _ in range(z)]
        self.pred = [[[] for _ in range(C)] for _ in range(z)]
        self.heap, self.hpos = np.zeros(z * C, np.int64), np.full(z * C, -1, np.int64)
        self.hpri, self.hsize = np.zeros(z * C), np.zeros(1, np.int64)

    def add(self, k, i, a, j, r):
        if self.n_iaj[k, i, a, j] == 0.0:
            self.succ[k][i][a].append(j)
            if i not in self.pred[k][j]:
                self.pred[k][j].append(i)
        self.n_iaj[k, i, a, j] += 1.0
        self.r_iaj[k, i, a, j] += r
        self.n_ia[k, i, a] += 1.0

    def q_update(self, k, i, a):
        n = self.n_ia[k, i, a]
        if n == 0.0:
            return
        gamma, z_alpha = WM.LP.fields(self.lp).gamma, WM.LP.fields(self.lp).z_alpha
        js = self.succ[k][i][a]
        cnt = [self.n_iaj[k, i, a, j] for j in js]
        rew = [self.r_iaj[k, i, a, j] for j in js]
        if WM.LP.fields(self.lp).non_pessimistic == 0.0:
            q = 0.0
            for j, c, r in zip(js, cnt, rew):
                q += (r + gamma * c * self.V[k, j]) / n
            self.Q[k, i, a] = q if abs(q) >= WM.LP.fields(self.lp).q_floor else 0.0
            return
        vals = [r / c + gamma * self.V[k, j] for j, c, r in zip(js, cnt, rew)]
        worst = min(range(len(js)), key=lambda m: (vals[m], m))  # the first on ties
        p_hat = cnt[worst] / n
        z2 = z_alpha * z_alpha
        p_low = (p_hat + z2 / (2.0 * n) - z_alpha * math.sqrt(p_hat * (1.0 - p_hat) / n + z2 / (4.0 * n * n))) / (1.0 + z2 / n)
        q = p_low * vals[worst]
        d_p, rest = p_low - p_hat, n - cnt[worst]
        for m in range(len(js)):
            if m != worst:
                q += (cnt[m] / n - d_p * cnt[m] / rest) * vals[m]
        self.Q[k, i, a] = q if abs(q) >= WM.LP.fields(self.lp).q_floor else 0.0

    def refresh(self, k, i):
        self.V[k, i] = self.Q[k, i].max()

    def learn(self, cells, a, r, cells_next, terminal):
        z, C = self.V.shape
        for k in range(z):
            self.add(k, cells[k], a, C - 1 if terminal else cells_next[k], r)
        for k in range(z):
            for b in range(4):
                self.q_update(k, cells[k], b)
            self.refresh(k, cells[k])
            self.Delta[k, cells[k]] = np.inf
            SW.heap_push(self.heap, self.hpos, self.hpri, self.hsize, k * C + cells[k], np.inf)
        n, u_max, eps = 0, int(WM.LP.fields(self.lp).u_max), WM.LP.fields(self.lp).epsilon
        while n < u_max and self.hsize[0] > 0:
            item = SW.heap_pop(self.heap, self.hpos, self.hpri, self.hsize)
            k, c = divmod(int(item), C)
            self.Delta[k, c] = 0.0
            for i in list(self.pred[k][c]):
                v_old = self.V[k, i]
                for b in range(4):
                    self.q_update(k, i, b)
                self.refresh(k, i)
                self.Delta[k, i] += self.V[k, i] - v_old
                if abs(self.Delta[k, i]) > eps:
                    SW.heap_push(self.heap, self.hpos, self.hpri, self.hsize, k * C + i, abs(self.Delta[k, i]))
                n += 1
                if n >= u_max:
                    break
        SW.heap_clear(self.heap, self.hpos, self.hsize)
        return n


def recorded_stream(filters, steps, seed):
    """The west player's (cells, action, reward, next cells, goal) of a real game of
    Opponent(0.25) against Opponent(0.5), its cells from ``filters``."""
    m = Match(1, {"t_end": steps})
    U = m.uniforms(np.random.default_rng(seed))
    west, east = Opponent(0.25), Opponent(0.5)
    cells = filters.cells(m.observe()[0])
    out = []
    for t in range(steps):
        west.act(m, 0, U[t])
        east.act(m, 1, U[t])
        a = int(m.actions[0])
        g = m.step(m.actions, U[t])
        nxt = filters.cells(m.observe()[0])
        out.append((cells, a, float(g), nxt, g != 0))
        cells = nxt
    return out


@pytest.mark.parametrize("reading,nonpess", [("default", 0.0), ("default", 1.0), ("joint", 1.0)])
def test_sparse_model_equals_the_dense_one_on_a_recorded_stream(reading, nonpess):
    filters = make_filters(1, 20, compose([f"reading={reading}"]).learner.filters)
    z, C = filters.z, filters.max_cells + 1
    lp = np.zeros(WM.N_LP)
    p = WM.LP.fields(lp)
    p.gamma, p.epsilon, p.u_max, p.non_pessimistic, p.z_alpha = 0.98, 0.01, 300, nonpess, 1.96
    sparse = WM.new_model(z, C, lp, S=2, P=2)
    dense = Dense(z, C, lp)
    stream = recorded_stream(filters, 1500, seed=5)
    assert sum(g for *_, g in stream) >= 2  # goals: terminal transitions are in the stream
    grew = 0
    for cells, a, r, nxt, goal in stream:
        if not WM.fits(sparse, 1):
            sparse = WM.grown(sparse, 1)
            grew += 1
        assert SW.learn_transition(cells, a, r, nxt, goal, sparse) == dense.learn(cells, a, r, nxt, goal)
    assert grew >= 3 and sparse.succ.shape[2] >= 4
    for name in ("Q", "V", "Delta", "n_ia"):
        np.testing.assert_array_equal(getattr(sparse, name), getattr(dense, name), err_msg=name)
    for k in range(z):
        for j in range(C):
            assert WM.predecessors(sparse, k, j) == dense.pred[k][j]
        for i in range(C):
            for a in range(4):
                js, counts, rewards = WM.successors(sparse, k, i, a)
                assert list(js) == dense.succ[k][i][a]
                np.testing.assert_array_equal(counts, dense.n_iaj[k, i, a, js])
                np.testing.assert_array_equal(rewards, dense.r_iaj[k, i, a, js])


def test_a_game_that_outgrows_the_model_resumes_where_it_stopped():
    """A training game on a model with tiny rows stops, grows and resumes: the same game, bit
    for bit, as on a model big enough from the start."""
    from learners.cmac_model import CMACModel

    cfg = compose(["team.size=3"])
    results = []
    for S in (1, 64):
        m = Match(3, {"t_end": 600})
        lrn = CMACModel(cfg.learner, m, 0, np.random.default_rng(0), 10)
        lrn.model = WM.new_model(lrn.filters.z, lrn.filters.max_cells + 1, lrn.lp, S=S, P=S)
        rng = np.random.default_rng(1)
        scores = [lrn.train_game(m, Opponent(0.5), m.uniforms(rng)) for _ in range(2)]
        results.append((scores, lrn.Q.copy(), lrn.updates, lrn.model.succ.shape[2]))
    (s1, q1, u1, S1), (s2, q2, u2, _) = results
    assert S1 > 1 and s1 == s2 and u1 == u2
    np.testing.assert_array_equal(q1, q2)
