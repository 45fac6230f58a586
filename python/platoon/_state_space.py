"""platoon.state_space(**model): the platoon as scipy.sparse matrices (A, B, C, D).

    x' = A x + B u,   y = C x + D u

for chosen inputs and outputs (model/state_space.h): for example ::

    import numpy as np, scipy.signal
    ss = platoon.state_space(n=10, inputs="leader", outputs="error")
    A, B, C, D = ss                       # scipy.sparse.csr_matrix each
    ss.states[:3], ss.outputs[:2]         # ['z_1', 'z_2', 'z_3'], ['e_1', 'e_2']
    scipy.signal.lsim((A.toarray(), B.toarray(), C.toarray(), D.toarray()), u, t)

The transfer function C (sI - A)^-1 B + D equals ``platoon.frequency``'s G_i for the same model,
input and output. Delayed members are refused (ValueError): a delay has no finite state space.
"""

# The "Returns" paragraph of platoon.state_space's docstring.
RETURNS = ("a platoon.StateSpace: the tuple (A, B, C, D) of scipy.sparse CSR matrices, with "
           "states, inputs, outputs (their names), output_vehicles (the follower of each output "
           "row) and info (n, nonzeros, files: those written, with out).")


class StateSpace(tuple):
    """(A, B, C, D) as scipy.sparse CSR matrices, with the names of the states, inputs and
    outputs (``states``, ``inputs``, ``outputs``), the follower of each output row
    (``output_vehicles``: leader 0, followers 1..N) and the other keys of
    ``platoon export --json`` (``info``)."""

    def __new__(cls, matrices, info):
        self = super().__new__(cls, matrices)
        self.info = info
        return self

    A = property(lambda self: self[0])
    B = property(lambda self: self[1])
    C = property(lambda self: self[2])
    D = property(lambda self: self[3])
    states = property(lambda self: self.info["states"])
    inputs = property(lambda self: self.info["inputs"])
    outputs = property(lambda self: self.info["outputs"])
    output_vehicles = property(lambda self: self.info["output_vehicles"])

    def __repr__(self):
        return (f"<platoon.StateSpace {self.A.shape[0]} states, inputs {self.inputs}, "
                f"{len(self.outputs)} outputs; nonzeros A {self.A.nnz}, B {self.B.nnz}, "
                f"C {self.C.nnz}, D {self.D.nnz}>")

    def to_dense(self):
        """(A, B, C, D) as numpy arrays, as scipy.signal.StateSpace takes them."""
        return tuple(m.toarray() for m in self)


def make(raw):
    """The StateSpace of the dict that _core.state_space returns."""
    import scipy.sparse
    matrices = []
    for name in "ABCD":
        shape, rows, cols, values = raw[name]
        matrices.append(scipy.sparse.csr_matrix((values, (rows, cols)), shape=tuple(shape)))
    info = {k: v for k, v in raw.items() if k not in ("A", "B", "C", "D")}
    return StateSpace(matrices, info)
