"""The registry names each algorithm once: its label in tables and its columns come from the class."""

import pytest

from hyperdvrp.algorithms import ALGORITHMS, Algorithm, UnknownAlgorithmError, algorithm_class, column, label


@pytest.mark.parametrize("name", ALGORITHMS)
def test_every_algorithm_has_its_name_a_label_and_a_column(name):
    cls = algorithm_class(name)
    assert cls.name == name
    assert label(name) == cls.label and label(name)
    assert column(name).isidentifier()


def test_the_papers_labels_and_columns():
    assert [label(a) for a in ("2mpso", "memso")] == ["2MPSO", "MEMSO"]
    assert [column(a) for a in ("2mpso", "memso")] == ["twompso", "memso"]


def test_a_new_algorithm_is_labelled_by_its_name_unless_it_says_otherwise():
    class Mine(Algorithm):
        name = "mine"

        def optimize(self, snapshot):
            raise NotImplementedError

    assert (Mine.label, Mine.column) == ("mine", "mine")


def test_an_unknown_name_is_refused():
    with pytest.raises(UnknownAlgorithmError, match="choose from"):
        label("nope")
