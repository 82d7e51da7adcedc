//! The service seen from outside: the HTTP client and an in-process server for tests and
//! benches, the fleet client that drives a remote optimiser, and replicas behind HAProxy.

pub mod client;
pub mod remote;
pub mod replicas;
