// SPDX-License-Identifier: MIT
// Parameters written once. Each parameter struct lists its fields beside it, with their key,
// help and limits (`visit_params`); each enum its words (`enum_words`). CLI flags, pipeline files,
// reports and range checks are all made from these lists, so a field is named, described and
// bounded in one place.
#pragma once

#include "colorsurf/core/error.h"
#include "colorsurf/core/types.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace colorsurf
{

/// One word of an enum, as users type it, with one line of help (what a panel's choice shows).
template <class E>
struct EnumWord
{
    E value;
    std::string_view word;
    std::string_view help;
};

/// An enum with a word table: `enum_words(E{})` found by argument-dependent lookup returns a
/// std::array of EnumWord<E>, declared beside the enum.
template <class E>
concept Worded = std::is_enum_v<E> && requires(E e)
{
    enum_words(e);
};

/// The word of `value` (the first one listed when it has several).
template <Worded E>
std::string_view to_word(E value)
{
    for (const auto& w : enum_words(E{}))
        if (w.value == value)
            return w.word;
    return "?";
}

/// What a parameter's number measures, for panels and reports.
enum class Unit
{
    None,
    Length,
    Degrees,
    Count,
    Fraction,
    Percent,
    ColorDistance,
    Pixels,
    Samples,
    Sigmas,
    EdgeLengths,
};

constexpr std::array<EnumWord<Unit>, 11> enum_words(Unit)
{
    return {{{Unit::None, "none", "a pure number or factor"},
             {Unit::Length, "length", "in the scan's units (whatever its coordinates are in)"},
             {Unit::Degrees, "degrees", "an angle in degrees"},
             {Unit::Count, "count", "points, faces, lines, iterations, neighbours"},
             {Unit::Fraction, "fraction", "a share, 0..1"},
             {Unit::Percent, "percent", "a share, 0..100"},
             {Unit::ColorDistance, "color distance",
              "a distance between two colors in the step's color metric"},
             {Unit::Pixels, "pixels", "image pixels"},
             {Unit::Samples, "samples", "points along a scan line"},
             {Unit::Sigmas, "sigmas", "standard deviations of a distribution"},
             {Unit::EdgeLengths, "edge lengths",
              "the mesh's mean edge length (squared for a time step)"}}};
}

/// What a parameter is: its key (snake_case: the pipeline-file and report key; the CLI flag is
/// "--" + key with '-' for '_' unless `flag` says otherwise), one line of help, and its limits.
struct ParamInfo
{
    std::string_view key;
    std::string_view help;
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool min_open = false; ///< min itself is not allowed
    bool max_open = false; ///< max itself is not allowed
    bool odd = false;      ///< an integer that must be odd
    /// The CLI flag when it is not derived from the key ("--color-boundary"), "-" for none. A
    /// flag starting with "--no-" switches a bool off.
    std::string_view flag = {};
    /// Values at which the field is derived from the data (0 = "from the spacing"): reports
    /// print the resolved value, --help says "default: derived".
    bool zero_derived = false;
    /// One of the step's stopping targets (decimate's faces, ratio, max_error): a target the
    /// user sets replaces the default targets they did not set (drop_default_targets).
    bool target = false;
    /// When the field applies: "KEY=WORD" with KEY a choice (enum) or bool field of the same
    /// struct and WORD one of its words (or true / false); "method=chord|height" for several.
    /// Empty: always. A field the user sets selects its word when they left KEY alone
    /// (apply_conditions), so `--radius` means the radius test from every front; a panel shows
    /// the field only while the condition holds.
    std::string_view applies = {};
    Unit unit = Unit::None;
    /// The top of a slider where `max` is infinite (0: none needed): a count or factor a user
    /// rarely goes beyond; for a Length, in multiples of the scan's median point spacing.
    double soft_max = 0.0;
    /// The CLI flag's help when the flag switches a bool that is true by default off (`help`
    /// says what the field does when true): "Do not keep color boundaries".
    std::string_view flag_help = {};
};

/// The limits of `info` as a phrase: "in (0, 180]", ">= 0", "odd, >= 3".
std::string describe_limits(const ParamInfo& info);

/// True when `value` lies within the limits of `info`.
bool within_limits(const ParamInfo& info, double value);

/// Throws InvalidParameter "NAME must be LIMITS, not VALUE" when `value` is outside the limits;
/// `name` is what the user typed (`--max-run`, `despike.max_run`).
void check_limits(const ParamInfo& info, double value, std::string_view name);

/// Checks every number of a parameter struct against its limits (visit_params), naming a
/// field out of range as "STRUCT.key" ("MeshSmoothParams.lambda must be in (0, 1], not 2").
template <class P>
void check_param_limits(P& params, std::string_view struct_name)
{
    visit_params(params,
                 [&](auto& field, const ParamInfo& info)
                 {
                     using T = std::decay_t<decltype(field)>;
                     if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>)
                         check_limits(info, static_cast<double>(field),
                                      std::string(struct_name) + "." + std::string(info.key));
                 });
}

/// The ParamInfo of the field `key` of P (a front checking one flag against the limits its field
/// states). Throws InvalidParameter for a key P does not list.
template <class P>
ParamInfo param_info(std::string_view key)
{
    P params{};
    ParamInfo found;
    bool seen = false;
    visit_params(params,
                 [&](auto&, const ParamInfo& info)
                 {
                     if (info.key == key)
                     {
                         found = info;
                         seen = true;
                     }
                 });
    if (!seen)
        throw InvalidParameter("param_info: no field \"" + std::string(key) + "\"");
    return found;
}

/// One column of E's word table (the words, or their help) as one static array.
template <Worded E, std::string_view EnumWord<E>::*Column>
inline constexpr auto kColumnOf = []
{
    constexpr auto table = enum_words(E{});
    std::array<std::string_view, table.size()> column{};
    for (std::size_t i = 0; i < table.size(); ++i)
        column[i] = table[i].*Column;
    return column;
}();

/// The words of E as one static array of string views.
template <Worded E>
inline constexpr const auto& kWordsOf = kColumnOf<E, &EnumWord<E>::word>;
/// The help of each word of E, in the order of kWordsOf<E>.
template <Worded E>
inline constexpr const auto& kWordHelpOf = kColumnOf<E, &EnumWord<E>::help>;

/// An enum field seen without its type: its words (with their help) and the index of its value
/// among them.
struct ChoiceRef
{
    std::span<const std::string_view> words;
    std::span<const std::string_view> help;
    void* field = nullptr;
    std::size_t (*index_of)(const void* field) = nullptr;
    void (*assign)(void* field, std::size_t index) = nullptr;

    std::size_t get() const { return index_of(field); }
    void set(std::size_t index) const { assign(field, index); }
};

/// A field seen without its struct's type, as the fronts bind flags and keys to it: a pointer
/// into one parameter struct (valid while the struct lives and does not move). Besides numbers,
/// bools and choices, a field may be a vector of numbers, unset until given (unset = none, or
/// derived from the data): a point (3 numbers: a viewpoint), a box (6: min, then max), a
/// quaternion (4: w, x, y, z) or a matrix (16: a 4x4 matrix row by row).
using ParamRef = std::variant<double*, std::uint32_t*, bool*, ChoiceRef, std::optional<Vec3d>*,
                              std::optional<BBox>*, std::optional<Vec4d>*, std::optional<Mat4d>*>;

/// Whether a ParamRef alternative is a vector field (point, box, quaternion, matrix).
template <class R>
inline constexpr bool kIsVectorRef =
    std::is_same_v<R, std::optional<Vec3d>*> || std::is_same_v<R, std::optional<BBox>*> ||
    std::is_same_v<R, std::optional<Vec4d>*> || std::is_same_v<R, std::optional<Mat4d>*>;

/// How many numbers a vector field takes (point 3, box 6, quaternion 4, matrix 16), 0 for any
/// other field.
std::size_t vector_size(const ParamRef& ref);
/// What a vector field is, as panels and `steps --json` name it: "point", "box", "quaternion"
/// or "matrix"; empty for any other field.
std::string_view vector_type(const ParamRef& ref);
/// Its numbers as a user types them: "x,y,z", "x0,y0,z0,x1,y1,z1", "qw,qx,qy,qz",
/// "16 numbers, row by row".
std::string_view vector_form(const ParamRef& ref);
/// The numbers a vector field holds, empty when unset (or for any other field); a matrix row
/// by row.
std::vector<double> vector_values(const ParamRef& ref);
/// Sets a vector field from its numbers (an empty list unsets it).
/// \throws InvalidParameter naming `name` for a wrong count, a number that is not finite, or a
/// box whose min exceeds its max on an axis.
void set_vector(const ParamRef& ref, std::span<const double> values, std::string_view name);

struct ParamField
{
    ParamInfo info;
    ParamRef ref;
};

/// The fields of `params` in the order visit_params lists them.
template <class P>
std::vector<ParamField> param_fields(P& params)
{
    std::vector<ParamField> out;
    visit_params(params,
                 [&](auto& field, const ParamInfo& info)
                 {
                     using T = std::remove_cvref_t<decltype(field)>;
                     if constexpr (Worded<T>)
                     {
                         ChoiceRef c;
                         c.words = kWordsOf<T>;
                         c.help = kWordHelpOf<T>;
                         c.field = &field;
                         c.index_of = [](const void* f)
                         {
                             const auto& words = enum_words(T{});
                             for (std::size_t i = 0; i < words.size(); ++i)
                                 if (words[i].value == *static_cast<const T*>(f))
                                     return i;
                             return std::size_t(0);
                         };
                         c.assign = [](void* f, std::size_t i)
                         { *static_cast<T*>(f) = enum_words(T{})[i].value; };
                         out.push_back({info, c});
                     }
                     else
                     {
                         static_assert(std::is_same_v<T, double> ||
                                           std::is_same_v<T, std::uint32_t> ||
                                           std::is_same_v<T, bool> ||
                                           std::is_same_v<T, std::optional<Vec3d>> ||
                                           std::is_same_v<T, std::optional<BBox>> ||
                                           std::is_same_v<T, std::optional<Vec4d>> ||
                                           std::is_same_v<T, std::optional<Mat4d>>,
                                       "a parameter is a double, a std::uint32_t, a bool, a "
                                       "worded enum, or an optional Vec3d, BBox, Vec4d or Mat4d");
                         out.push_back({info, &field});
                     }
                 });
    return out;
}

/// Copies the value of field `from` into field `to` (two views of one field of two structs).
inline void assign_field(const ParamField& from, const ParamField& to)
{
    std::visit(
        [&](const auto& src)
        {
            using R = std::decay_t<decltype(src)>;
            if constexpr (std::is_same_v<R, ChoiceRef>)
                std::get<ChoiceRef>(to.ref).set(src.get());
            else
                *std::get<R>(to.ref) = *src;
        },
        from.ref);
}

/// When `was_set` says the user set a target field (ParamInfo::target), every target field they
/// did not set goes to 0 ("none"), so `--faces 20000` is not cut short by a default `ratio`.
template <class WasSet>
void drop_default_targets(const std::vector<ParamField>& fields, WasSet&& was_set)
{
    // A target typed as 0 ("none") sets nothing: the defaults stay.
    auto set = [&](const ParamField& f)
    {
        if (!f.info.target || !was_set(f.info))
            return false;
        if (const auto* number = std::get_if<double*>(&f.ref))
            return **number != 0.0;
        if (const auto* count = std::get_if<std::uint32_t*>(&f.ref))
            return **count != 0;
        return true;
    };
    bool any = false;
    for (const ParamField& f : fields)
        any = any || set(f);
    if (!any)
        return;
    for (const ParamField& f : fields)
        if (f.info.target && !set(f))
        {
            if (auto* const* number = std::get_if<double*>(&f.ref))
                **number = 0.0;
            else if (auto* const* count = std::get_if<std::uint32_t*>(&f.ref))
                **count = 0;
        }
}

/// How a front names a field in messages ("--radius", "outliers.radius").
using FieldNamer = std::function<std::string(const ParamInfo&)>;

/// `message` with every "XxxParams.key" that names one of `fields` renamed as the front names
/// it: an algorithm names a field by its struct ("SynthParams.lines"), the user typed "--lines"
/// or "synth.lines".
std::string front_names(std::string message, const std::vector<ParamField>& fields,
                        const FieldNamer& name);

/// The rule of ParamInfo::applies for the fields the user set (`was_set`): a field whose
/// condition does not hold selects its word when the user left the condition's field alone;
/// throws InvalidParameter when they set it otherwise ("--k applies only when method is
/// statistical, and --method says radius"), when two fields they set need different words, or
/// when a field applies to several words and none is chosen.
void apply_conditions(const std::vector<ParamField>& fields,
                      const std::function<bool(const ParamInfo&)>& was_set, const FieldNamer& name);

/// The words of the condition `applies` holds for ("method=chord|height": chord, height) and
/// its key; empty key for an empty condition.
struct Condition
{
    std::string_view key;
    std::vector<std::string_view> words;
};
Condition parse_condition(std::string_view applies);

/// Whether the condition of `field` holds in `fields` (true for a field without one).
bool condition_holds(const std::vector<ParamField>& fields, const ParamField& field);

} // namespace colorsurf
