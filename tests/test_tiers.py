"""The suite's two tiers (tests/conftest.py): the default run leaves out
the tests marked slow, ``--slow`` adds them, ``-m`` chooses for itself."""

import pytest

pytest_plugins = ["pytester"]

TESTS = """
import pytest

def test_quick():
    pass

@pytest.mark.slow
def test_long():
    pass
"""


@pytest.fixture
def project(pytester, monkeypatch):
    # Only the hooks under test: no plugin loaded from entry points (a second
    # each run otherwise).
    monkeypatch.setenv("PYTEST_DISABLE_PLUGIN_AUTOLOAD", "1")
    pytester.makeconftest(
        "from tests.conftest import pytest_addoption, pytest_collection_modifyitems\n")
    pytester.makeini("[pytest]\nmarkers =\n    slow: long\n")
    pytester.makepyfile(test_two=TESTS)
    return pytester


@pytest.mark.parametrize("args, passed, deselected", [
    ((), ["test_quick"], 1),
    (("--slow",), ["test_quick", "test_long"], 0),
    (("-m", "slow"), ["test_long"], 1),
    (("-m", "not slow"), ["test_quick"], 1),
])
def test_which_tests_run(project, args, passed, deselected):
    result = project.runpytest_inprocess("-p", "no:cacheprovider", "-v", *args)
    result.assert_outcomes(passed=len(passed), deselected=deselected)
    for name in passed:
        result.stdout.fnmatch_lines([f"*::{name} PASSED*"])
