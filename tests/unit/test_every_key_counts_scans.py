"""The every-key table (tests.unit.test_every_key_counts) of the scanning tools, in a file
of its own so that the test workers (one file each) run the two halves side by side."""
import pytest

from tests.unit.test_every_key_counts import SCAN_TOOLS, check_every_key, check_table


@pytest.mark.parametrize("tool", SCAN_TOOLS)
def test_the_table_lists_every_key(tool):
    check_table(tool)


@pytest.mark.parametrize("tool", SCAN_TOOLS)
def test_every_key_is_used_rejected_or_warned(tool):
    check_every_key(tool)
