"""Counts of the fuzz suite's outcomes, printed at the end of the session."""

from collections import Counter

#: outcome -> count: "cases", "clear errors", "other exceptions", "silent garbage", "hangs",
#: "data lost" (the last four must stay zero)
OUTCOMES = Counter()


def pytest_terminal_summary(terminalreporter):
    if OUTCOMES:
        names = ("cases", "succeeded", "clear errors", "other exceptions", "silent garbage",
                 "hangs", "data lost")
        terminalreporter.write_line("fuzz: " + ", ".join(f"{name} {OUTCOMES[name]}"
                                                         for name in names))
