//! Empty: the check is this crate's build script, which runs before mssao's build script links
//! the `shaderc` crate.
