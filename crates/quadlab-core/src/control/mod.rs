//! Flight control, the room and scenarios (issue 3).
