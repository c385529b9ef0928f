"""Type stubs of the native module (Rust, PyO3) behind the ``thermofrac`` package."""

from typing import Any, Callable, Dict, List, Optional, Tuple

__version__: str

class SolverError(RuntimeError):
    """A computation failed: a solver, a sample or the sweep store."""

ProgressCallback = Callable[[str, int, int], None]

def simulate(
    command: str, options: Dict[str, Any], progress: Optional[ProgressCallback] = None, trace: Optional[str] = None
) -> str:
    """Runs ``modulus``, ``strength`` or ``lifetime``; the command line's JSON document."""

def defaults() -> str:
    """The engine's defaults of the keywords that have one, as JSON."""

def backends() -> List[Tuple[str, str]]:
    """``(name, description)`` of every backend, ``auto`` first."""

def check_plan(file: str, text: str) -> str:
    """Checks a plan's TOML text; its canonical form as JSON."""

def run_plan(
    file: str,
    text: str,
    db: str,
    threads: Optional[int] = None,
    shard: Optional[str] = None,
    replan: bool = False,
    progress: Optional[ProgressCallback] = None,
) -> str:
    """Runs a plan into a store; ``{planned, already, written, stored}`` as JSON."""

def load_store(db: str) -> str:
    """A store's JSON export: ``{plan, samples, points}``."""

class Network:
    """One sample's network in equilibrium (see ``thermofrac.Network``)."""

    def __init__(self, options: Dict[str, Any]) -> None: ...
    @property
    def seed(self) -> int: ...
    @property
    def shape(self) -> Tuple[int, int, int]: ...
    @property
    def description(self) -> str: ...
    @property
    def node_count(self) -> int: ...
    @property
    def spring_count(self) -> int: ...
    @property
    def spanning(self) -> bool: ...
    def springs(self) -> Tuple[bytes, bytes]: ...
    def positions(self) -> bytes: ...
    def intact(self) -> bytes: ...
    def thresholds(self) -> bytes: ...
    def stiffnesses(self) -> bytes: ...
    def displacement(self) -> bytes: ...
    def forces(self) -> bytes: ...
    def modulus(self) -> float: ...
    def break_springs(self, springs: List[int]) -> None: ...
    def next_break(self) -> Optional[Tuple[int, float]]: ...
    def step(self) -> Optional[Tuple[int, float]]: ...
    def critical_force(self) -> str: ...
    def run_lifetime(
        self, options: Dict[str, Any], trace: bool = False, frames: int = 0
    ) -> Tuple[str, Optional[bytes], Optional[Tuple[int, int, bytes]]]: ...
