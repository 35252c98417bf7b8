"""Progress bars (tqdm) where the run asks for them, the bare iterable otherwise."""
from __future__ import annotations


def bar(it, show: bool, **kw):
    if not show:
        return it
    from tqdm import tqdm
    return tqdm(it, **kw)
