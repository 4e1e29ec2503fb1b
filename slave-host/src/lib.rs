//! The co-simulation slave that the master algorithms of `cosim` drive ([`Slave`],
//! [`EndingSlave`]) and its host in a child process ([`isolate`]): a slave, typically an
//! FMU instance, whose crash, abort, `exit()` or hang ends only the child, while the master
//! reports it and keeps what it computed. Neither knows FMI: an FMU instance becomes a
//! slave in `cosim` (`cosim::master::FmuSlave`).

pub mod isolate;
mod slave;

pub use slave::{EndingSlave, Slave, SlaveError};
