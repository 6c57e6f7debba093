"""Fuzz target py-args: command-line values of any text, through the
parsers of `--vary` (sweep.parse_vary and check_axes, with and without
--grid) and of `--set` (settings.parse, for `run` and for `linearize`, then
applied to scenario 5 as `run` does). The first byte picks the parser; the
rest, decoded as the command line is (UTF-8 with surrogate escapes), is
split at newlines into the arguments. A bad argument gets a ValueError
(BadSetting is one), which the command line prints as a message; anything
else is a failure."""

import dataclasses
import math

from common import FMUS, MESSAGES, run, scenarios, settings, sweep

SCENARIO = scenarios.load()[0]


def test(data: bytes):
    if not data:
        return
    mode, text = data[0] % 4, data[1:].decode("utf-8", "surrogateescape")
    texts = text.split("\n")[:8]
    try:
        if mode < 2:
            grid = mode == 1
            axes = [sweep.parse_vary(t, grid) for t in texts]
            sweep.check_axes(axes, FMUS)
            for a in axes:
                assert math.isfinite(a.lo) and math.isfinite(a.hi) and a.lo <= a.hi
                if grid:
                    assert a.count >= 1
        elif mode == 2:
            values, given = settings.parse(texts, FMUS)
            sc = scenarios.override(SCENARIO, values)
            sc = dataclasses.replace(sc, overrides=given)
            assert sc.n_steps >= 1 and sc.stem
        else:
            settings.parse(texts, {"plant": FMUS["plant"]}, components=("plant",), master=False,
                           connected=settings.TRIMMED)
    except MESSAGES:
        return


if __name__ == "__main__":
    run(test)
