//! graph-core: Grotto's graph model, the compiler to bytecode and back, the cached evaluator,
//! project files and edit commands — everything the editor and the command line stand on, usable
//! and tested without any GUI. Nothing here is written per operator: the registry, parameters and
//! file keys all come from the runtime's operator list.

pub mod atomic;
pub mod check;
pub mod compile;
pub mod decompile;
pub mod edit;
pub mod eval;
pub mod model;
pub mod project;
pub mod registry;
pub mod sizemap;
pub mod value;

pub use atomic::write_atomic;
pub use check::{GraphError, find_cycle, kind_text, number_text, validate};
pub use compile::{CompileOptions, Compiled, Span, compile, compile_with};
pub use decompile::{DecompileError, decompile};
pub use edit::{Edit, EditError, History};
pub use eval::{CacheStats, EvalError, Evaluation, Evaluator};
pub use model::{Graph, Link, Node, NodeId, Output, Size};
pub use project::{Loaded, ProjectError, Warning};
pub use registry::{OperatorInfo, ParamInfo, PinInfo, Registry, Widget, category_name, registry};
pub use sizemap::{NodeBytes, Packer, PackerWork, SizeMap, size_map, size_map_counted};
pub use value::{ParamValue, RawJson, Stop, quantised};
