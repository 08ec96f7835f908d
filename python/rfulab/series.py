"""Helpers between load_dataset's columns and the (N, 3) / (N, 4) arrays the functions take."""

import numpy as np


def vec_columns(table, stem, unit):
    """(N, 3) array of the columns <stem>_x_<unit>, <stem>_y_<unit>, <stem>_z_<unit> of a
    {column: array} dict, e.g. vec_columns(imu, "gyr", "rad_s")."""
    return np.column_stack([table[f"{stem}_{a}_{unit}"] for a in "xyz"])


def quat_columns(table, name):
    """(N, 4) [w, x, y, z] array of the columns <name>_qw.._qz, e.g. quat_columns(truth, "q_WS")."""
    return np.column_stack([table[f"{name}_q{c}"] for c in "wxyz"])


def imu_arrays(imu):
    """(t_s (N,), gyr (N, 3) [rad/s], acc (N, 3) [m/s^2], mag_uT (N, 3) [uT]) of one IMU of a
    trial of load_dataset(), in the sensor frame S: the arguments of estimate_orientation()."""
    return (np.asarray(imu["t_s"]), vec_columns(imu, "gyr", "rad_s"),
            vec_columns(imu, "acc", "m_s2"), vec_columns(imu, "mag", "uT"))
