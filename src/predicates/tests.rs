//! placeholder: the owner of this file replaces it.
