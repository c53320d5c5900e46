#pragma once
// The JSON side of the Modbus drivers: a drive family's register map file (config/drives/*.json) and
// an axis's /axes/N/backend parameters, read with ConfigNode so that every error names the file, the
// JSON pointer, the value and the bound (docs/gantry-config.md, "modbus").
#include <filesystem>
#include <memory>

#include "base/config_node.h"
#include "drivers/modbus_axis.h"
#include "drivers/register_map.h"

namespace gantry::drivers::config {

RegisterMap read_register_map(const std::filesystem::path& file);
RegisterMap parse_register_map(const nlohmann::json& doc, const std::filesystem::path& file);

struct ModbusAxisConfig {
  ModbusLinkOptions link;
  ModbusAxisOptions axis;
  std::shared_ptr<const RegisterMap> map;
};

// `params` is the axis's backend object; the register map path is relative to `config_dir`.
ModbusAxisConfig parse_modbus_axis(const ConfigNode& params, const std::filesystem::path& config_dir);

// counts_per_unit, sign and home_counts of an axis's modbus backend (home_position: the axis's).
CountScale parse_count_scale(const ConfigNode& params);

// "HOST:PORT" with a port in [1, 65535].
ModbusTcp parse_tcp_endpoint(const ConfigNode& n, const std::string& key);
// {"device", "baud", "parity": "none" | "even" | "odd", "data_bits", "stop_bits"} (serial_config.h).
ModbusRtu parse_rtu(const ConfigNode& n);

}  // namespace gantry::drivers::config
