%YAML:1.0
---ö’–‘ ša: 40
ha---ö’–‘ šacamera:
cs: None
camera: