"""Type stubs of the task2morph package (see its module docstring)."""

import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = Union[Sequence[float], npt.NDArray[np.float64]]
PathLike = Union[str, os.PathLike[str]]

class Task2MorphError(ValueError):
    """A task2morph input or run failed; the message is the command line's one-line error."""

class ExtrapolationWarning(UserWarning):
    """A task feature lies outside the range the network was trained on."""

def scenarios() -> List[Dict[str, Any]]:
    """Per scenario: name, features (name, unit, description, range), loss_terms, default_task,
    horizon, sub_steps, morph_bounds, morph_params, control_dim, max_iter, schedule."""

def episode(
    scenario: str,
    task: Optional[ArrayLike],
    morph: ArrayLike,
    controls: Union[ArrayLike, str],
    scene: Optional[PathLike] = ...,
    object_file: Optional[PathLike] = ...,
) -> Dict[str, Any]:
    """loss (float), terms (dict), dl_dmorph (9,), dl_dcontrols (control_dim,), warnings."""

def design(
    scenario: Optional[str],
    task: Optional[ArrayLike] = ...,
    method: str = ...,
    max_iter: Optional[int] = ...,
    seed: int = ...,
    model: Optional[PathLike] = ...,
    on_episode: Optional[Callable[[Dict[str, Any]], Optional[bool]]] = ...,
    *,
    controls: Optional[str] = ...,
    init_morph: Optional[ArrayLike] = ...,
    scene: Optional[PathLike] = ...,
    object_file: Optional[PathLike] = ...,
    from_result: Optional[PathLike] = ...,
) -> Dict[str, Any]:
    """The fields of the `design --out` JSON file, numeric lists as arrays."""

def predict(
    scenario: str, task: Optional[ArrayLike] = ..., model: Optional[PathLike] = ...
) -> Dict[str, Any]:
    """morph (9,) or (n, 9), spread (same shape), members (int), model (str)."""

def cli(argv: Union[str, Sequence[Union[str, os.PathLike[str]]]]) -> None: ...
def train(
    scenario: str,
    out: PathLike,
    *,
    quiet: bool = ...,
    tasks: Optional[int] = ...,
    seed: Optional[int] = ...,
    recipe: Optional[str] = ...,
    checkpoint: Optional[PathLike] = ...,
    resume: Optional[PathLike] = ...,
    force: bool = ...,
    max_iter: Optional[int] = ...,
    hidden: Optional[Sequence[int]] = ...,
    **options: Any,
) -> Dict[str, str]:
    """model, log_csv, log_png: the files written."""

def refit(
    scenario: str,
    from_: Union[PathLike, Sequence[PathLike]],
    out: PathLike,
    **options: Any,
) -> str: ...
def experiment(
    which: str,
    *,
    out: PathLike,
    dirs: Optional[Sequence[PathLike]] = ...,
    quiet: bool = ...,
    scenario: Optional[str] = ...,
    tasks: Optional[int] = ...,
    seed: Optional[int] = ...,
    shard: Optional[str] = ...,
    methods: Optional[Sequence[str]] = ...,
    max_iter: Optional[int] = ...,
    model: Optional[PathLike] = ...,
    resume: bool = ...,
    **options: Any,
) -> Optional[Dict[str, Any]]:
    """The experiment's summary.json when it wrote one."""

def export(
    morph: ArrayLike,
    out_dir: PathLike,
    scenario: Optional[str] = ...,
    lower: float = ...,
    upper: float = ...,
    force: bool = ...,
) -> str:
    """The URDF's path."""
