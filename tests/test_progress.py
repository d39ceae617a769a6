"""The progress bars (auv_fmu.util.ProgressBar of the case study and the mission, monte_carlo.Progress):
redrawn in place (\\r frames) only on a terminal; in a log at most a start and an end line."""

import io

import pytest

from auv_fmu.monte_carlo import Progress
from auv_fmu.util import ProgressBar


class Terminal(io.StringIO):
    def isatty(self):
        return True


def drive_bar(stream):
    bar = ProgressBar("closed loop", stream=stream)
    bar(0.0)
    for i in range(1, 6001):  # a 60 s run at 10 ms
        bar(i / 6000)
    bar.close()
    return stream.getvalue()


def drive_monte_carlo(stream):
    p = Progress(100, stream=stream)
    for _ in range(100):
        p.last_draw = -1.0  # as if 0.2 s had passed since the last frame: a terminal would redraw
        p.update(1)
    p.close()
    return stream.getvalue()


@pytest.mark.parametrize("drive", [drive_bar, drive_monte_carlo])
def test_a_log_gets_a_start_and_an_end_line_and_no_frames(drive):
    text = drive(io.StringIO())
    assert "\r" not in text
    lines = text.splitlines()
    assert len(lines) == 2, lines
    assert text.endswith("\n")


def test_the_end_line_says_how_far_it_got():
    log = io.StringIO()
    bar = ProgressBar("mission forward", stream=log)
    bar(0.0)
    bar(0.5)
    bar.close()  # e.g. a failed simulation: the end line says 50 %
    assert log.getvalue().splitlines() == ["mission forward: started", log.getvalue().splitlines()[1]]
    assert log.getvalue().splitlines()[1].startswith("mission forward: 50 % after ")
    assert drive_monte_carlo(io.StringIO()).splitlines()[-1].startswith("monte carlo [" + "#" * 30 + "] 100/100 runs")


@pytest.mark.parametrize("drive, frames", [(drive_bar, 51), (drive_monte_carlo, 101)])
def test_a_terminal_gets_the_frames(drive, frames):
    text = drive(Terminal())
    assert text.count("\r") == frames  # 0, 2, ..., 100 %; the monte carlo start and every update
    assert text.endswith("\n")


def test_a_closed_or_plain_stream_is_no_terminal():
    closed = io.StringIO()
    closed.close()
    from auv_fmu.util import is_terminal

    assert not is_terminal(closed) and not is_terminal(object()) and is_terminal(Terminal())
