#pragma once
// Object paths of the trajectory layout (formats/FORMAT.md), shared by the writer and the reader.
namespace grancorr::formats::layout {
inline constexpr const char* grains = "/particles/grains";
inline constexpr const char* diameter = "/particles/grains/diameter";
inline constexpr const char* mass = "/particles/grains/mass";
inline constexpr const char* box = "/particles/grains/box";
inline constexpr const char* edges = "/particles/grains/box/edges";
inline constexpr const char* position = "/particles/grains/position";
inline constexpr const char* velocity = "/particles/grains/velocity";
inline constexpr const char* force = "/particles/grains/force";
inline constexpr const char* angular_velocity = "/particles/grains/angular_velocity";
inline constexpr const char* le_offset = "/particles/grains/lees_edwards/offset";
inline constexpr const char* contacts = "/contacts";
inline constexpr const char* observables = "/observables";
inline constexpr const char* parameters = "/parameters";
}  // namespace grancorr::formats::layout
