-- wrk script: POST /v1/predict with the REST gateway's JSON body, one grid
-- (base64, read from $LOCOMEM_WRK_GRID_B64) and rotating session ids so that
-- no session has two requests in flight (sessions per thread > connections).
-- The server stamps each event with its own clock (no "timestamp" field).
local grid_file = os.getenv("LOCOMEM_WRK_GRID_B64")
local sessions = tonumber(os.getenv("LOCOMEM_WRK_SESSIONS") or "200")
local grid = assert(io.open(grid_file, "rb")):read("*a"):gsub("%s", "")
local threads = {}
local thread_id = 0

function setup(thread)
  thread_id = thread_id + 1
  thread:set("tid", thread_id)
  table.insert(threads, thread)
end

local counter = 0
function request()
  counter = counter + 1
  local sid = string.format("wrk-%d-%d", tid, counter % sessions)
  local body = '{"session_id":"' .. sid .. '","command":"I\'m walking forward.","grid":"' .. grid .. '"}'
  return wrk.format("POST", "/v1/predict", { ["Content-Type"] = "application/json" }, body)
end

local errors = 0
function response(status, headers, body)
  if status ~= 200 then errors = errors + 1 end
end
