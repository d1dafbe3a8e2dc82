"""hh solve says what it runs before it runs it, and refuses a store it could not write before the runs."""

from helpers import one_line_error, run_cli

BUDGET = 2_000


def test_hh_solve_train_says_what_it_runs(capsys, tmp_path):
    store = tmp_path / "s.sqlite"
    rc, _, err = run_cli(capsys, ["hh", "solve", "c50", "--store", str(store), "--budget", str(BUDGET), "--train"])
    assert rc == 0
    line = next(line for line in err.splitlines() if "running" in line)
    chosen, other = ("memso", "2mpso") if "running memso" in line else ("2mpso", "memso")
    assert line.startswith(f"hyperdvrp: note: running {chosen} (the choice, predicted ratio ")
    assert f"at budget {BUDGET}, then {other} (--train); both runs are stored" in line


def test_hh_solve_train_refuses_a_store_in_a_missing_folder_before_running(capsys, tmp_path):
    line = one_line_error(*run_cli(capsys, ["hh", "solve", "c50", "--store", str(tmp_path / "no" / "s.sqlite"),
                                            "--train"])[::2])
    assert "does not exist" in line
    assert "running" not in line


def test_hh_solve_output_never_replaces_the_instance(capsys, tmp_path):
    from hyperdvrp.core._instance import shipped_path

    vrp = tmp_path / "day.vrp"
    vrp.write_text(shipped_path("c50").read_text())
    line = one_line_error(*run_cli(capsys, ["hh", "solve", str(vrp), "-o", str(vrp), "--store",
                                            str(tmp_path / "s.sqlite")])[::2])
    assert "is an input of this command" in line
