"""A run's logs (agents.run_log): a resumed run drops what was logged after its checkpoint."""

import csv

from agents.run_log import (
    EPISODE_FIELDS,
    UPDATE_FIELDS,
    VALIDATION_CSV,
    VALIDATION_FIELDS,
    RunLog,
)


def write(path, fields, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, restval="0")
        w.writeheader()
        w.writerows(rows)


def column(path, key):
    with open(path, newline="") as f:
        return [int(row[key]) for row in csv.DictReader(f)]


def test_a_resumed_log_keeps_the_rows_up_to_its_checkpoint_by_global_step(tmp_path):
    episodes = [{"episode": e, "global_step": 40 * e} for e in (1, 2, 3, 4)]
    write(tmp_path / "episodes.csv", EPISODE_FIELDS, episodes)
    updates = [{"update": u, "global_step": s} for u, s in ((1, 110), (3, 130), (5, 150))]
    write(tmp_path / "updates.csv", UPDATE_FIELDS, updates)
    # A TQC run validates before its first gradient step (learning_starts): update 0 twice.
    validations = [{"update": 0, "global_step": 50}, {"update": 0, "global_step": 150}]
    write(tmp_path / VALIDATION_CSV, VALIDATION_FIELDS, validations)

    RunLog(tmp_path, resumed_at=(2, 130)).close()  # 2 episodes and 130 steps saved

    assert column(tmp_path / "episodes.csv", "episode") == [1, 2]
    assert column(tmp_path / "updates.csv", "global_step") == [110, 130]
    assert column(tmp_path / VALIDATION_CSV, "global_step") == [50]
