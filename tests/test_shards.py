"""The test shards of CI's perturbed stage ($PPTC_TEST_SHARD, tests/conftest.py)."""
import pytest

from conftest import in_shard, parse_shard


def test_shards_partition_the_tests():
    names = [f"tests/test_x.py::test_{k}" for k in range(400)]
    a = [s for s in names if in_shard(s, 0, 2)]
    b = [s for s in names if in_shard(s, 1, 2)]
    assert sorted(a + b) == sorted(names) and not set(a) & set(b)
    assert 150 < len(a) < 250  # a checksum spreads names about evenly (measured: 400 names split 197/203 or so)


@pytest.mark.parametrize("text", ["", "2/2", "1", "a/b", "-1/2", "0/0"])
def test_bad_shard_is_refused_naming_the_variable(text):
    with pytest.raises(ValueError, match="PPTC_TEST_SHARD"):
        parse_shard(text)


def test_good_shard():
    assert parse_shard("1/2") == (1, 2)
