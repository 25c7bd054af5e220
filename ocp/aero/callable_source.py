"""A Python function as an exact aerodynamic source, with its exact derivatives when it
has them (:class:`CallableSource`; the protocol is :class:`ocp.aero.base.AeroSource`)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Literal

import casadi as ca
import numpy as np

from ocp.aero.base import check_points, dynamic_dict
from ocp.model.aero_box import COEFFICIENTS, AeroBox

__all__ = ["CallableSource"]


class CallableSource:
    """Wrap a user function ``fn(alpha, mach, delta_e) -> (CL, CD, Cm)`` as a source.

    Parameters
    ----------
    name : str
    fn : callable
        Called once per :meth:`evaluate` with three arrays of shape (n,) (rad, -, rad);
        returns three array-likes broadcastable to (n,).
    box : AeroBox
    dynamic : mapping, optional
        Any of ``CLq, Cmq, CLadot, Cmadot`` (per radian); missing keys are 0.
    gradient : callable, "casadi" or None
        Exact input derivatives, which the database can fit by gradient-enhanced Kriging
        (``[aero] gradient``, :func:`ocp.aero.base.gradient_use`):

        * a callable ``gradient(alpha, mach, delta_e) -> (dCL, dCD, dCm)``, each of shape
          (n, 3) = d/d(alpha, mach, delta_e) per rad, -, rad;
        * ``"casadi"``: ``fn`` is called once with CasADi SX symbols (write it with
          arithmetic and ``casadi`` functions); values and derivatives (by AD) are then
          evaluated from that expression;
        * None (default): no derivatives (``has_gradient`` is False).
    """

    def __init__(
        self,
        name: str,
        fn: Callable[..., Sequence[np.ndarray]],
        box: AeroBox,
        dynamic: Mapping[str, float] | None = None,
        gradient: Callable[..., Sequence[np.ndarray]] | Literal["casadi"] | None = None,
    ) -> None:
        if not callable(fn):
            raise ValueError(f"{name}: fn must be callable, got {type(fn).__name__}")
        if not isinstance(box, AeroBox):
            raise ValueError(f"{name}: box must be an AeroBox, got {type(box).__name__}")
        if not (gradient is None or gradient == "casadi" or callable(gradient)):
            raise ValueError(f"{name}: gradient={gradient!r}: allowed a callable, 'casadi' or None")
        self.name, self.fn, self.box = name, fn, box
        self._dynamic = dynamic_dict(dynamic, name)
        self.gradient_fn = gradient
        self.has_gradient = gradient is not None
        self._casadi = self._trace(fn, name) if gradient == "casadi" else None

    @staticmethod
    def _trace(fn: Callable[..., Sequence], name: str) -> ca.Function:
        """``(alpha, mach, delta_e) -> (values (3,), Jacobian (3, 3))`` of ``fn`` on SX."""
        x = [ca.SX.sym(n) for n in ("alpha", "mach", "delta_e")]
        out = fn(*x)
        if not isinstance(out, Sequence) or len(out) != 3:
            raise ValueError(f"{name}: fn must return (CL, CD, Cm)")
        y = ca.vertcat(*[ca.SX(v) for v in out])
        return ca.Function("callable_source", x, [y, ca.jacobian(y, ca.vertcat(*x))])

    def evaluate(self, X: np.ndarray) -> dict[str, np.ndarray]:
        """CL, CD, Cm at rows of ``X`` (n, 3); each (n,)."""
        X = check_points(X, self.box, self.name)
        if self._casadi is not None:
            out = np.asarray(self._casadi.map(X.shape[0])(*X.T[:, None, :])[0])
        else:
            out = self.fn(X[:, 0], X[:, 1], X[:, 2])
        if not isinstance(out, Sequence | np.ndarray) or len(out) != 3:
            raise ValueError(f"{self.name}: fn must return (CL, CD, Cm)")
        res = {}
        for key, v in zip(COEFFICIENTS, out, strict=True):
            arr = np.broadcast_to(np.asarray(v, dtype=float), (X.shape[0],)).copy()
            if not np.all(np.isfinite(arr)):
                i = int(np.argmax(~np.isfinite(arr)))
                raise ValueError(f"{self.name}: fn returned non-finite {key} at point {i}")
            res[key] = arr
        return res

    def gradient(self, X: np.ndarray) -> dict[str, np.ndarray]:
        """d(CL, CD, Cm) / d(alpha, mach, delta_e) at rows of ``X`` (n, 3); each (n, 3).

        Raises
        ------
        ValueError
            The source was made without ``gradient``, or the gradient function returned
            the wrong shape or non-finite values.
        """
        if self.gradient_fn is None:
            raise ValueError(f"{self.name}: no exact derivatives (made without gradient=)")
        X = check_points(X, self.box, self.name)
        n = X.shape[0]
        if self._casadi is not None:
            jac = np.asarray(self._casadi.map(n)(*X.T[:, None, :])[1])  # (3, 3n)
            out = list(jac.reshape(3, n, 3))
        else:
            out = self.gradient_fn(X[:, 0], X[:, 1], X[:, 2])
        if not isinstance(out, Sequence | np.ndarray) or len(out) != 3:
            raise ValueError(f"{self.name}: gradient must return (dCL, dCD, dCm)")
        res = {}
        for key, v in zip(COEFFICIENTS, out, strict=True):
            arr = np.asarray(v, dtype=float)
            if arr.shape != (n, 3):
                raise ValueError(
                    f"{self.name}: gradient returned d{key} of shape {arr.shape}; expected "
                    f"({n}, 3) = d/d(alpha, mach, delta_e)"
                )
            if not np.all(np.isfinite(arr)):
                i = int(np.argmax(~np.all(np.isfinite(arr), axis=1)))
                raise ValueError(f"{self.name}: gradient returned non-finite d{key} at point {i}")
            res[key] = arr.copy()
        return res

    def dynamic_derivatives(self) -> dict[str, float]:
        """CLq, Cmq, CLadot, Cmadot (per radian)."""
        return dict(self._dynamic)
