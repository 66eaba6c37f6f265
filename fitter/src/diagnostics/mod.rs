//! Studies that explain the models' residual error; not part of the model-building path.

pub mod elastic;
