"""The conditions of a study, looked up by id."""

from __future__ import annotations

from trustscout.study.config.design import Cell, enumerate_cells
from trustscout.study.config.schema import StudyConfig
from trustscout.study.robot_factory import per_config


class UnknownCondition(LookupError):
    pass


def cells(cfg: StudyConfig) -> list[Cell]:
    return per_config(cfg, "cells", lambda: enumerate_cells(cfg.design))


def find_cell(cfg: StudyConfig, cell_id: str) -> Cell:
    for cell in cells(cfg):
        if cell.id == cell_id:
            return cell
    known = [c.id for c in cells(cfg)]
    hint = ", ".join(known[:6]) + (f", … ({len(known)} in all)" if len(known) > 6 else "")
    raise UnknownCondition(f"unknown condition {cell_id!r}; conditions: {hint}")
