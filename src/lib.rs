//! dynimp: force-controlled contact simulation of a 6-DOF arm.
