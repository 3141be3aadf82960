"""The event queue: an indexed binary min-heap over grains, keyed by each grain's pending event time.

``heap[k]`` is the grain in slot k, ``hpos[i]`` the slot of grain i, ``evt[i]`` its event time [cs]; ties are
broken by grain index, so the order (and a run) does not depend on how the heap was built
(docs/event-engine.md, "Event queue and cells"). O(log N) per change.
"""

from __future__ import annotations

from vibrobed._jit import njit


@njit(cache=True, inline="always")
def _less(evt, a, b):
    ta = evt[a]
    tb = evt[b]
    return ta < tb or (ta == tb and a < b)


@njit(cache=True, inline="always")
def _swap(heap, hpos, a, b):
    """Swap heap slots a and b and keep hpos (grain -> slot) in step."""
    t = heap[a]
    heap[a] = heap[b]
    heap[b] = t
    hpos[heap[a]] = a
    hpos[heap[b]] = b


@njit(cache=True)
def heap_fix(heap, hpos, evt, i, n):
    """Restore the order of the heap (its first n entries) after grain i's event time changed."""
    k = hpos[i]
    # up
    while k > 0:
        p = (k - 1) >> 1
        if _less(evt, heap[k], heap[p]):
            _swap(heap, hpos, k, p)
            k = p
        else:
            break
    # down
    while True:
        l = 2 * k + 1
        if l >= n:
            break
        best = l
        r = l + 1
        if r < n and _less(evt, heap[r], heap[l]):
            best = r
        if _less(evt, heap[best], heap[k]):
            _swap(heap, hpos, k, best)
            k = best
        else:
            break
