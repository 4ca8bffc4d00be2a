"""Central differences, for the tests that check an exact Jacobian against its function."""
import numpy as np


def central_differences(f, x, h: float) -> np.ndarray:
    """d f / d x at x: column j is (f(x + h e_j) - f(x - h e_j)) / 2h (f: vector of a vector)."""
    x = np.asarray(x, float)
    cols = []
    for j in range(len(x)):
        d = np.zeros(len(x))
        d[j] = h
        cols.append((np.asarray(f(x + d)) - np.asarray(f(x - d))) / (2 * h))
    return np.column_stack(cols)
