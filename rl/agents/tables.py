"""The tables of a tabular learner as a torch module, so that they save and load as weights.

Every learner that ``ldlf train`` runs has a ``network`` whose ``state_dict`` is written as
``model.pt`` and read back by ``--init-from`` (:func:`~ldlf.rl.agents.checkpoint.load_into`).
A tabular learner's weights are numpy arrays; :class:`TableModule` registers each of them as
a buffer *sharing its memory*, so saving reads the live table and loading writes into it.

Example:
    >>> import numpy as np
    >>> q = np.zeros((2, 3))
    >>> m = TableModule("q-table", q=q)
    >>> q[1, 2] = 5.0
    >>> float(m.state_dict()["q"][1, 2])
    5.0
    >>> _ = m.load_state_dict({"q": torch.ones(2, 3)})
    >>> float(q.sum())
    6.0
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

__all__ = ["TableModule"]


class TableModule(nn.Module):
    """Numpy tables as buffers of a module (no parameters, no forward pass).

    Args:
        kind: what the tables are (shown as ``.kind``, like the networks' kind).
        tables: the arrays by buffer name; each must be C-contiguous and writable (it is
            shared, not copied).
    """

    def __init__(self, kind: str, **tables: np.ndarray) -> None:
        """Register the tables (see the class docstring)."""
        super().__init__()
        self.kind = kind
        for name, table in tables.items():
            if not (table.flags.c_contiguous and table.flags.writeable):
                raise ValueError(f"expected a contiguous writable table {name!r}")
            self.register_buffer(name, torch.from_numpy(table))
