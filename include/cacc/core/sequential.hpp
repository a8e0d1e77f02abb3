#pragma once
/// \file
/// A network's topology as one flat type list: Sequential<Input<32,32,3>, Conv2D<32,5>, ...>.
/// Every layer's output shape is derived at compile time; a layer that does not fit its input stops
/// the build at a static_assert whose instantiation names the layer's index and input shape.
#include "cacc/core/layer.hpp"
#include "cacc/core/shape.hpp"
#include "cacc/core/topology.hpp"

#include <array>
#include <cstddef>
#include <tuple>
#include <utility>

namespace cacc {

template <class In, Layer... Ls>
struct Sequential {
  static_assert(sizeof(In) == 0, "cacc: a Sequential's first type must be Input<H, W, C>");
};

template <int H, int W, int C, Layer... Ls>
struct Sequential<Input<H, W, C>, Ls...> {
  static constexpr std::size_t depth = sizeof...(Ls);
  static_assert(depth > 0, "cacc: a Sequential needs at least one layer");

  template <std::size_t I>
  using layer = std::tuple_element_t<I, std::tuple<Ls...>>;

  static constexpr std::array<LayerInfo, depth> infos{Ls::info...};

  /// dims[0] is the input shape, dims[i + 1] the output shape of layer i.
  static constexpr std::array<DynShape, depth + 1> dims = [] {
    std::array<DynShape, depth + 1> d{};
    d[0] = DynShape{H, W, C};
    std::size_t i = 0;
    ((d[i + 1] = Ls::out(d[i]), ++i), ...);
    return d;
  }();

  /// shape<0> is the input, shape<i + 1> the output of layer i.
  template <std::size_t I>
  using shape = Shape<dims[I].h, dims[I].w, dims[I].c>;
  using input_shape = shape<0>;
  using output_shape = shape<depth>;

private:
  template <std::size_t... Is>
  static constexpr bool check_all(std::index_sequence<Is...>) {
    return (layer<Is>::template check<int(Is), shape<Is>>() && ...);
  }
  static_assert(check_all(std::make_index_sequence<depth>{}));

public:
  /// Multiply-adds of conv2d and dense layers, counted as 2 FLOPs each.
  static constexpr double flops() {
    double f = 0;
    std::size_t i = 0;
    ((f += Ls::flops(dims[i]), ++i), ...);
    return f;
  }

  static Topology topology() {
    Topology t;
    t.input = dims[0];
    std::size_t i = 0;
    ((t.layers.push_back(LayerDesc{std::string(Ls::kind), Ls::canonical(),
                                   Ls::info.linear
                                       ? std::string(act_name(Ls::info.act))
                                       : std::string(),
                                   dims[i], dims[i + 1], Ls::params(dims[i])}),
      ++i),
     ...);
    return t;
  }
};

} // namespace cacc
