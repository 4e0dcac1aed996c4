"""The two graph algorithms `check` needs - strongly connected components and a cycle in
one - without importing networkx (which costs `check` 0.15 s of startup). Iterative, so a
deep chain cannot overflow the stack; deterministic in the order nodes and edges were
added."""

from __future__ import annotations

from collections.abc import Iterator


class Digraph:
    def __init__(self) -> None:
        self.succ: dict[str, dict[str, object]] = {}

    def add_node(self, n: str) -> None:
        self.succ.setdefault(n, {})

    def add_edge(self, a: str, b: str, data: object = None) -> None:
        self.add_node(a)
        self.add_node(b)
        self.succ[a].setdefault(b, data)

    def has_edge(self, a: str, b: str) -> bool:
        return b in self.succ.get(a, {})

    def components(self) -> Iterator[set[str]]:
        """Strongly connected components (Tarjan, iterative)."""
        index: dict[str, int] = {}
        low: dict[str, int] = {}
        on: set[str] = set()
        stack: list[str] = []
        counter = 0
        for root in self.succ:
            if root in index:
                continue
            work: list[tuple[str, Iterator[str]]] = [(root, iter(self.succ[root]))]
            index[root] = low[root] = counter
            counter += 1
            stack.append(root)
            on.add(root)
            while work:
                v, it = work[-1]
                advanced = False
                for w in it:
                    if w not in index:
                        index[w] = low[w] = counter
                        counter += 1
                        stack.append(w)
                        on.add(w)
                        work.append((w, iter(self.succ[w])))
                        advanced = True
                        break
                    if w in on:
                        low[v] = min(low[v], index[w])
                if advanced:
                    continue
                work.pop()
                if work:
                    u = work[-1][0]
                    low[u] = min(low[u], low[v])
                if low[v] == index[v]:
                    comp: set[str] = set()
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        comp.add(w)
                        if w == v:
                            break
                    yield comp

    def cycle_in(self, comp: set[str]) -> list[tuple[str, str]]:
        """The edges of one cycle inside a strongly connected component: from its first
        node (in insertion order), the first edges that lead back to it."""
        start = next(n for n in self.succ if n in comp)
        parent: dict[str, str] = {}
        seen = {start}
        queue = [start]
        while queue:  # breadth first: the shortest way back to start
            v = queue.pop(0)
            for w in self.succ[v]:
                if w == start:
                    path = [(v, w)]
                    while v != start:
                        path.append((parent[v], v))
                        v = parent[v]
                    return path[::-1]
                if w in comp and w not in seen:
                    seen.add(w)
                    parent[w] = v
                    queue.append(w)
        return []
