//! Blood flow. The 1D model (`one_d`) pairs with the ring wall for straight vessels; its FMI
//! adapter is in `fmu`.

pub mod one_d;
