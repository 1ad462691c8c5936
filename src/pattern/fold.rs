//! FOLD import (see the module docs of crate::pattern).
