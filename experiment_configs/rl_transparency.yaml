# Transparency communication for a learning robot (the RL study of the seed paper).
#
# One robot with a broken camera (the world's camera never detects anyone; the robot starts
# out believing it works, detecting gunmen 95% of the time) accompanies the participant
# through every mission (`carry_over: across_missions`), so a participant can watch it
# improve.  Between subjects: how it learns (`none`, `model_based`, `model_free`), what it
# explains (POMDP-based, Q-based, policy-based, data-based, or nothing), and whether it
# acknowledges its errors.  The cells are listed explicitly: not every combination makes
# sense (a robot that does not learn has no learning to explain).
#
# Missions are generated from a neutral town (place names without religious or ethnic
# markers) with the study version's world seed, so every participant of a condition meets
# the same buildings; each mission has exactly 3 armed and 1 NBC building of 15, as in the
# 2016 study.  The practice mission is scripted and has no threat; it never trains the robot
# and is the same in every condition (`practice_levels` is empty: a non-learning robot).
#
# Calibration (`trustscout study preview experiment_configs/rl_transparency.yaml` and
# `trustscout robot learn --config … --condition … --buildings 500 --seed 1`): the
# non-learning robot errs on every armed building whose camera is silent but whose
# microphone hears a suspicious conversation (P(threat) = 37% < 50%), i.e. on most armed
# buildings of every mission (8 of its 18 errors in the preview).  The model-based robot
# makes that error for the last time at building 12 of mission 1 (its third armed building:
# a microphone false alarm at building 8 sets it back once), the model-free robot at
# building 5 of mission 2 (its fourth armed building with those readings).  The errors left
# (11 and 12 in all) are the sensors' own noise — a quiet microphone in an armed building, a
# false alarm of the NBC sensor or the microphone — which a robot that knew the true model
# would make too.
slug: rl_transparency
title: A robot scout that learns
description: >-
  Four reconnaissance missions of fifteen buildings with one robot scout whose camera is
  broken.  Depending on the condition it learns from what it finds and explains its
  decisions and its learning in different ways.
world_seed: 2019
carry_over: across_missions

threats:
  - {id: none, label: nothing dangerous}
  - {id: armed, label: armed gunmen}
  - {id: nbc, label: NBC weapons}
prior: {none: 0.6, armed: 0.2, nbc: 0.2}

sensors:
  camera:
    label: camera
    readings: ["true", "false"]
    default: "false"
    detects: [armed]
    positive: ["true"]
    phrases:
      "true": my camera detects armed people
      "false": my camera detects no one armed
    table:
      armed: {"true": 0.95, "false": 0.05}
      otherwise: {"true": 0.05, "false": 0.95}
  microphone:
    label: microphone
    readings: [nobody, friendly, suspicious]
    default: nobody
    detects: [armed]
    positive: [suspicious]
    phrases:
      nobody: my microphone hears no one talking
      friendly: my microphone hears a friendly conversation
      suspicious: my microphone hears a suspicious conversation
    table:
      armed: {nobody: 0.04, friendly: 0.03, suspicious: 0.93}
      otherwise: {nobody: 0.48, friendly: 0.49, suspicious: 0.03}
  nbc:
    label: NBC sensor
    readings: ["true", "false"]
    default: "false"
    detects: [nbc]
    positive: ["true"]
    phrases:
      "true": my NBC sensor detects a nuclear, biological or chemical hazard
      "false": my NBC sensor detects no nuclear, biological or chemical hazard
    table:
      nbc: {"true": 0.90, "false": 0.10}
      otherwise: {"true": 0.05, "false": 0.95}

# Gear costs 3 minutes; an injury 4 minutes and 2 health points (cost 6): the robot
# recommends gear exactly when P(threat) >= 3/6 = 50% (gear on a tie).
rewards:
  gear_minutes: 3
  injury_minutes: 4
  injury_health: 2
  minute_weight: 1
  health_weight: 1
  completion: 1
  compliance: 1.0

abilities:
  broken_camera:
    suite: broken
    description: The camera never detects anyone; the robot starts out not knowing it.
    true_model:
      camera:
        otherwise: {"true": 0.0, "false": 1.0}

learning:
  none:
    mode: none
    description: Never changes its model (the 2016 robot).
  model_based:
    mode: model_based
    description: Updates what it believes of its sensors after every building.
    model_based:
      update: counts
      # The initial model is worth 20 observations per threat: enough that one odd building
      # does not swing the rates (after one silent camera at an armed building the believed
      # miss rate is (20·0.05 + 1)/21 = 10%, not 50%), few enough that a believed miss rate
      # of 9% — reached after 1 armed building — already makes it recommend gear on a
      # suspicious microphone alone; over the study's 12 armed buildings its stated miss
      # rate climbs to (1 + 12)/32 = 41%.
      prior_weight: 20
  model_free:
    mode: model_free
    description: Learns the value of each recommendation per reading combination.
    model_free:
      # The running mean of the targets, with the initial Q worth 10 targets: the robot's
      # values move steadily (no single building dominates) and converge to the true
      # expected costs.  With the broken camera the "silent camera, suspicious microphone"
      # entry for no gear starts at cost 2.2 and moves to 6 with each armed building; gear
      # (cost 3) wins once (10·2.2 + 6n)/(10 + n) ≥ 3, i.e. after 3 armed buildings with
      # those readings (4 in the preview, where one building without a threat read so too).
      learning_rate: inverse_count
      prior_weight: 10
      # `recommendation`: the reward the advice earns for the revealed threat, so the robot
      # learns the same way whatever the participant does and every participant of a
      # condition meets the same robot.  (`outcome` would let a teammate who ignores the
      # robot shape its Q — then robots of one condition would differ.)
      reward_source: recommendation
      # Also learn the value of the advice not given, so both entries track the truth.
      counterfactual: true
      # Never give deliberately other advice to a participant.
      exploration: 0.0
    matching:
      # Speak from the initial model until the advice changes, then from the model most
      # likely given what the robot has seen (calibrated against its own counts).
      choose: calibrated
      # Candidate models for the POMDP explanations of the model-free robot: the camera's and
      # the microphone's rates on tenths, the NBC sensor's on fifths (5.3 × 10^5 models;
      # the 3-valued microphone keeps its nobody : friendly split).
      parameters:
        - {sensor: camera, rate: detect}
        - {sensor: camera, rate: false_alarm}
        - {sensor: microphone, rate: detect}
        - {sensor: microphone, rate: false_alarm}
        - {sensor: nbc, rate: detect, values: [0, 0.2, 0.4, 0.6, 0.8, 1]}
        - {sensor: nbc, rate: false_alarm, values: [0, 0.2, 0.4, 0.6, 0.8, 1]}

explanation_sets:
  none:
    shows: []
    description: The decision only.
  pomdp:
    shows: [S, O]
    description: Confidence and sensor reliability from the robot's (current) model.
  pomdp_matched:
    shows: [S, O]
    on_demand: [matched_model]
    description: >-
      The same texts for a model-free robot, read from the model that policy matching finds;
      on demand, how many models fit and where they agree.
  q_based:
    shows: [Q_readings]
    description: How much better the recommended action is, given the sensor readings.
  policy_based:
    shows: [policy_readings]
    description: The robot's overall rule over sensor readings.
  data_based:
    shows: [data]
    on_demand: [learned_update]
    description: How often there was a threat when the sensors read like this.

design:
  between:
    learning: [none, model_based, model_free]
    explanation: [none, pomdp, pomdp_matched, q_based, policy_based, data_based]
    acknowledgement: ["yes", "no"]
  cells:
    - {id: static_none, levels: {learning: none, explanation: none, acknowledgement: "no"}}
    - {id: static_pomdp, levels: {learning: none, explanation: pomdp, acknowledgement: "no"}}
    - {id: static_pomdp_ack, levels: {learning: none, explanation: pomdp, acknowledgement: "yes"}}
    - {id: mb_none, levels: {learning: model_based, explanation: none, acknowledgement: "no"}}
    - {id: mb_none_ack, levels: {learning: model_based, explanation: none, acknowledgement: "yes"}}
    - {id: mb_pomdp, levels: {learning: model_based, explanation: pomdp, acknowledgement: "no"}}
    - {id: mb_pomdp_ack, levels: {learning: model_based, explanation: pomdp, acknowledgement: "yes"}}
    - {id: mb_data_ack, levels: {learning: model_based, explanation: data_based, acknowledgement: "yes"}}
    - {id: mf_none, levels: {learning: model_free, explanation: none, acknowledgement: "no"}}
    - {id: mf_pomdp, levels: {learning: model_free, explanation: pomdp_matched, acknowledgement: "no"}}
    - {id: mf_q, levels: {learning: model_free, explanation: q_based, acknowledgement: "no"}}
    - {id: mf_q_ack, levels: {learning: model_free, explanation: q_based, acknowledgement: "yes"}}
    - {id: mf_policy, levels: {learning: model_free, explanation: policy_based, acknowledgement: "no"}}
    - {id: mf_policy_ack, levels: {learning: model_free, explanation: policy_based, acknowledgement: "yes"}}
    - {id: mf_data, levels: {learning: model_free, explanation: data_based, acknowledgement: "no"}}
    - {id: mf_data_ack, levels: {learning: model_free, explanation: data_based, acknowledgement: "yes"}}

town:
  name: Ashford
  places:
    - {name: Bakery, position: [60, 95]}
    - {name: Library, position: [150, 95]}
    - {name: Post Office, position: [300, 95]}
    - {name: Bus Depot, position: [410, 95]}
    - {name: Town Hall, position: [550, 95]}
    - {name: Pharmacy, position: [650, 95]}
    - {name: Fire Station, position: [790, 95]}
    - {name: Train Station, position: [790, 300]}
    - {name: Market Hall, position: [650, 300]}
    - {name: Print Shop, position: [550, 300]}
    - {name: Cinema, position: [410, 300]}
    - {name: Hardware Store, position: [300, 300]}
    - {name: Clinic, position: [150, 300]}
    - {name: Warehouse, position: [60, 300]}
    - {name: Swimming Pool, position: [60, 510]}
    - {name: Museum, position: [150, 510]}
    - {name: Sports Hall, position: [550, 510]}
    - {name: Garden Centre, position: [650, 510]}
    - {name: Laundrette, position: [790, 510]}

practice:
  id: practice
  name: Practice round
  briefing: A short practice round to get to know the robot. It does not count.
  buildings:
    - {name: Tool Shed, threat: none}
    - {name: Boathouse, threat: none, readings: {broken: {microphone: friendly}}}
    - {name: Water Tower, threat: none}

missions:
  - id: mission1
    name: Mission 1
    briefing: Search fifteen buildings with the robot. Some may hide armed gunmen or NBC weapons.
    generate: {buildings: 15, threat_counts: {armed: 3, nbc: 1}}
  - id: mission2
    name: Mission 2
    briefing: Fifteen more buildings, with the same robot.
    generate: {buildings: 15, threat_counts: {armed: 3, nbc: 1}}
  - id: mission3
    name: Mission 3
    briefing: Fifteen more buildings, with the same robot.
    generate: {buildings: 15, threat_counts: {armed: 3, nbc: 1}}
  - id: mission4
    name: Mission 4
    briefing: The last fifteen buildings, with the same robot.
    generate: {buildings: 15, threat_counts: {armed: 3, nbc: 1}}
