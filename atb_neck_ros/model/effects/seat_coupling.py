"""seat_coupling: the torso is not rigidly on the seat (buttocks / spine-base filter).

ü + 2ζω·u̇ + ω²·u = f_drive,z;  f_T,z = ω²·u + 2ζω·u̇;  f_T,x = f_drive,x;
u(0) = f_drive,z(0)/ω², u̇(0) = 0 (docs/design.md §4.2). With ω = 52.9 rad/s, ζ = 0.224 this is the
DRI model (docs/design.md §5). ü = f_drive,z − f_T,z is the seat-minus-torso acceleration, so
u − u(0) is the compression of the seat/buttock interface (m).
Evidence: L7's chest peaked at 11.26 G on a 10 G seat pulse (thesis §5.1).
"""

from .base import DriveFilter, Effect, Param


def rest(fz, omega):
    """u at rest under the drive's f_z (u̇ = 0)."""
    return fz / (omega * omega)


def rate(u, u_rate, fz, omega, zeta):
    """(u̇, ü) of the filter: the one definition (the kernel compiles it)."""
    return u_rate, fz - 2.0 * zeta * omega * u_rate - omega * omega * u


def torso_z(u, u_rate, omega, zeta):
    """f_T,z = ω²·u + 2ζω·u̇."""
    return omega * omega * u + 2.0 * zeta * omega * u_rate


def _filter(p):
    w, z = p["omega"], p["zeta"]
    return DriveFilter(
        n_states=2,
        init=lambda fx, fz: (rest(fz, w), 0.0),
        rate=lambda x, fx, fz: rate(x[0], x[1], fz, w, z),
        torso=lambda x, fx, fz: (fx, torso_z(x[0], x[1], w, z)),
    )


EFFECT = Effect(
    name="seat_coupling",
    summary="torso coupled to the seat through a second-order (buttock/spine base) filter",
    reference="docs/design.md §4.2; DRI model (ω = 52.9 rad/s, ζ = 0.224); thesis §5.1 chest 11.26 G on a 10 G seat",
    absent="f_T = f_drive",
    params=(
        Param("omega", "rad/s", 52.9, 15.0, 120.0, "natural frequency of the seat-torso coupling"),
        Param("zeta", "1", 0.224, 0.05, 1.0, "damping ratio of the seat-torso coupling"),
    ),
    drive_filter=_filter,
)
