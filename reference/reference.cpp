// Faithful re-implementations of the seeds' algorithms live in this folder, one file per
// seed algorithm; they are linked into tests and benchmarks only, never into the apps.
namespace handsight::reference {
int reference_library_version() { return 1; }
}  // namespace handsight::reference
