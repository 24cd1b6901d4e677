// SPDX-License-Identifier: MIT
#include "colorsurf/core/params.h"

#include <algorithm>
#include <cctype>

namespace colorsurf
{

std::string describe_limits(const ParamInfo& info)
{
    const bool low = std::isfinite(info.min);
    const bool high = std::isfinite(info.max);
    std::string out = info.odd ? "odd, " : "";
    if (low && high)
        return out + "in " + (info.min_open ? "(" : "[") + readable_number(info.min) + ", " +
               readable_number(info.max) + (info.max_open ? ")" : "]");
    if (low)
        return out + (info.min_open ? "> " : ">= ") + readable_number(info.min);
    if (high)
        return out + (info.max_open ? "< " : "<= ") + readable_number(info.max);
    return out + "finite";
}

bool within_limits(const ParamInfo& info, double value)
{
    if (!std::isfinite(value))
        return false;
    if (info.min_open ? !(value > info.min) : !(value >= info.min))
        return false;
    if (info.max_open ? !(value < info.max) : !(value <= info.max))
        return false;
    return !info.odd || std::fmod(value, 2.0) == 1.0;
}

void check_limits(const ParamInfo& info, double value, std::string_view name)
{
    if (!within_limits(info, value))
        throw InvalidParameter(std::string(name) + " must be " + describe_limits(info) + ", not " +
                               readable_number(value));
}

Condition parse_condition(std::string_view applies)
{
    Condition c;
    const std::size_t eq = applies.find('=');
    if (eq == std::string_view::npos)
        return c;
    c.key = applies.substr(0, eq);
    std::string_view rest = applies.substr(eq + 1);
    while (!rest.empty())
    {
        const std::size_t bar = rest.find('|');
        c.words.push_back(rest.substr(0, bar));
        rest = bar == std::string_view::npos ? std::string_view() : rest.substr(bar + 1);
    }
    return c;
}

namespace
{

const ParamField* find_field(const std::vector<ParamField>& fields, std::string_view key)
{
    for (const ParamField& f : fields)
        if (f.info.key == key)
            return &f;
    return nullptr;
}

// The word a choice or bool field holds now.
std::string_view word_of(const ParamField& field)
{
    if (const auto* choice = std::get_if<ChoiceRef>(&field.ref))
        return choice->words[choice->get()];
    if (const auto* flag = std::get_if<bool*>(&field.ref))
        return **flag ? "true" : "false";
    return {};
}

void set_word(const ParamField& field, std::string_view word)
{
    if (const auto* choice = std::get_if<ChoiceRef>(&field.ref))
    {
        for (std::size_t i = 0; i < choice->words.size(); ++i)
            if (choice->words[i] == word)
                choice->set(i);
    }
    else if (const auto* flag = std::get_if<bool*>(&field.ref))
        **flag = word == "true";
}

std::string listed(const std::vector<std::string_view>& words)
{
    std::string out;
    for (std::size_t i = 0; i < words.size(); ++i)
        out += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + std::string(words[i]);
    return out;
}

} // namespace

bool condition_holds(const std::vector<ParamField>& fields, const ParamField& field)
{
    const Condition c = parse_condition(field.info.applies);
    const ParamField* key = c.key.empty() ? nullptr : find_field(fields, c.key);
    if (key == nullptr)
        return true;
    const std::string_view now = word_of(*key);
    return std::find(c.words.begin(), c.words.end(), now) != c.words.end();
}

void apply_conditions(const std::vector<ParamField>& fields,
                      const std::function<bool(const ParamInfo&)>& was_set, const FieldNamer& name)
{
    // The condition keys the user left alone, and the first set field that relies on each.
    std::vector<std::pair<std::string_view, const ParamField*>> claimed;
    for (const ParamField& f : fields)
    {
        if (f.info.applies.empty() || !was_set(f.info))
            continue;
        const Condition c = parse_condition(f.info.applies);
        const ParamField* key = find_field(fields, c.key);
        if (key == nullptr)
            continue;
        const bool holds = condition_holds(fields, f);
        const std::string want = listed(c.words);
        if (was_set(key->info))
        {
            if (!holds)
                throw InvalidParameter(name(f.info) + " applies only when " + std::string(c.key) +
                                       " is " + want + ", and " + name(key->info) + " says " +
                                       std::string(word_of(*key)));
            continue;
        }
        const auto by = std::find_if(claimed.begin(), claimed.end(),
                                     [&](const auto& k) { return k.first == c.key; });
        if (by != claimed.end())
        {
            if (!holds)
                throw InvalidParameter(name(f.info) + " applies only when " + std::string(c.key) +
                                       " is " + want + ", and " + name(by->second->info) +
                                       " only when it is " + std::string(word_of(*key)) +
                                       ": give one of them");
            continue;
        }
        if (!holds)
        {
            if (c.words.size() != 1)
                throw InvalidParameter(name(f.info) + " applies only when " + std::string(c.key) +
                                       " is " + want + ": say which with " + name(key->info));
            set_word(*key, c.words.front());
        }
        claimed.emplace_back(c.key, &f);
    }
}

namespace
{

struct VectorKind
{
    std::size_t size;
    std::string_view type, form;
};

VectorKind vector_kind(const ParamRef& ref)
{
    if (std::holds_alternative<std::optional<Vec3d>*>(ref))
        return {3, "point", "x,y,z"};
    if (std::holds_alternative<std::optional<BBox>*>(ref))
        return {6, "box", "x0,y0,z0,x1,y1,z1"};
    if (std::holds_alternative<std::optional<Vec4d>*>(ref))
        return {4, "quaternion", "qw,qx,qy,qz"};
    if (std::holds_alternative<std::optional<Mat4d>*>(ref))
        return {16, "matrix", "16 numbers, row by row"};
    return {0, "", ""};
}

} // namespace

std::size_t vector_size(const ParamRef& ref)
{
    return vector_kind(ref).size;
}

std::string_view vector_type(const ParamRef& ref)
{
    return vector_kind(ref).type;
}

std::string_view vector_form(const ParamRef& ref)
{
    return vector_kind(ref).form;
}

std::vector<double> vector_values(const ParamRef& ref)
{
    if (const auto* point = std::get_if<std::optional<Vec3d>*>(&ref); point && **point)
        return {(**point)->x(), (**point)->y(), (**point)->z()};
    if (const auto* box = std::get_if<std::optional<BBox>*>(&ref); box && **box)
    {
        const BBox& b = ***box;
        return {b.min.x(), b.min.y(), b.min.z(), b.max.x(), b.max.y(), b.max.z()};
    }
    if (const auto* q = std::get_if<std::optional<Vec4d>*>(&ref); q && **q)
        return {(**q)->x(), (**q)->y(), (**q)->z(), (**q)->w()};
    if (const auto* m = std::get_if<std::optional<Mat4d>*>(&ref); m && **m)
    {
        std::vector<double> rows;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                rows.push_back((***m)(r, c));
        return rows;
    }
    return {};
}

void set_vector(const ParamRef& ref, std::span<const double> values, std::string_view name)
{
    const VectorKind kind = vector_kind(ref);
    const std::size_t n = kind.size;
    if (n == 0)
        throw InvalidParameter(std::string(name) + ": not a vector parameter");
    if (!values.empty() && values.size() != n)
        throw InvalidParameter(std::string(name) + ": takes " + std::to_string(n) + " numbers (" +
                               std::string(kind.form) + "), not " + std::to_string(values.size()));
    for (const double v : values)
        if (!std::isfinite(v))
            throw InvalidParameter(std::string(name) + ": every number must be finite");
    if (auto* const* point = std::get_if<std::optional<Vec3d>*>(&ref))
    {
        **point = values.empty() ? std::nullopt
                                 : std::optional<Vec3d>(Vec3d(values[0], values[1], values[2]));
        return;
    }
    if (auto* const* q = std::get_if<std::optional<Vec4d>*>(&ref))
    {
        // The numbers in the order typed (qw, qx, qy, qz), not Eigen's quaternion order.
        **q = values.empty()
                  ? std::nullopt
                  : std::optional<Vec4d>(Vec4d(values[0], values[1], values[2], values[3]));
        return;
    }
    if (auto* const* m = std::get_if<std::optional<Mat4d>*>(&ref))
    {
        if (values.empty())
            **m = std::nullopt;
        else
        {
            Mat4d matrix;
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c)
                    matrix(r, c) = values[static_cast<std::size_t>(r * 4 + c)];
            **m = matrix;
        }
        return;
    }
    auto* const box = std::get<std::optional<BBox>*>(ref);
    if (values.empty())
    {
        *box = std::nullopt;
        return;
    }
    BBox b;
    b.min = Vec3d(values[0], values[1], values[2]);
    b.max = Vec3d(values[3], values[4], values[5]);
    for (int a = 0; a < 3; ++a)
        if (b.min[a] > b.max[a])
            throw InvalidParameter(std::string(name) + ": the box's min exceeds its max on " +
                                   std::string(1, char('x' + a)));
    *box = b;
}

std::string front_names(std::string message, const std::vector<ParamField>& fields,
                        const FieldNamer& name)
{
    static constexpr std::string_view kTail = "Params.";
    auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
    for (std::size_t at = message.find(kTail); at != std::string::npos;
         at = message.find(kTail, at + 1))
    {
        std::size_t begin = at;
        while (begin > 0 && word(message[begin - 1]))
            --begin;
        const std::size_t key_begin = at + kTail.size();
        std::size_t end = key_begin;
        while (end < message.size() && word(message[end]))
            ++end;
        const std::string_view key(message.data() + key_begin, end - key_begin);
        const auto f = std::find_if(fields.begin(), fields.end(),
                                    [&](const ParamField& p) { return p.info.key == key; });
        if (f == fields.end())
            continue;
        const std::string named = name(f->info);
        message.replace(begin, end - begin, named);
        at = begin + named.size() - 1;
    }
    return message;
}

} // namespace colorsurf
