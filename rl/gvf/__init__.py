"""General value functions (Sutton et al. 2011) and Horde, with temporal formulas as questions.

Modules:
    gvf: a GVF (target policy, cumulant, continuation) and its exact values; option
        models and successor features as GVFs.
    horde: many GVFs learned off-policy from one behaviour stream.
    formula_gvf: temporal formulas as GVF questions over the product with their DFA.
"""

from ldlf.rl.gvf.formula_gvf import FormulaHorde, FormulaQuestion, spec_questions
from ldlf.rl.gvf.gvf import GVF, gvf_values
from ldlf.rl.gvf.horde import Horde

__all__ = ["FormulaHorde", "FormulaQuestion", "GVF", "Horde", "gvf_values", "spec_questions"]
