//! What each key does, per screen: the picker, the parameter form, a live run, a replay,
//! and the `:` prompt (open a scene or recording, steer, set a form key, jump).

use super::super::form::Form;
use super::super::replay::{PLAY_SPEEDS, Replay};
use super::{App, Mode, Prompt, PromptKind};
use crate::run::Command;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

impl App {
    pub fn handle_key(&mut self, key: KeyEvent) {
        if key.modifiers.contains(KeyModifiers::CONTROL) && key.code == KeyCode::Char('c') {
            self.quit = true;
            return;
        }
        if self.prompt.is_some() {
            return self.prompt_key(key);
        }
        let typing =
            self.mode == Mode::Form && self.form.as_ref().is_some_and(|f| f.editing.is_some());
        if !typing {
            match key.code {
                KeyCode::Char('?') => return self.help = !self.help,
                KeyCode::Esc if self.help => return self.help = false,
                KeyCode::Char('q') => return self.quit = true,
                _ => {}
            }
        }
        self.message = None;
        match self.mode {
            Mode::Picker => self.picker_key(key),
            Mode::Form => self.form_key(key),
            Mode::Live => self.live_key(key),
            Mode::Replay => self.replay_key(key),
        }
    }

    fn go_back(&mut self) {
        match self.back {
            Some(m) => {
                self.stop_run();
                self.replay = None;
                self.mode = m;
            }
            None => self.quit = true,
        }
    }

    fn picker_key(&mut self, key: KeyEvent) {
        match key.code {
            KeyCode::Up | KeyCode::Char('k') => self.picker.move_by(-1),
            KeyCode::Down | KeyCode::Char('j') => self.picker.move_by(1),
            KeyCode::PageUp => self.picker.move_by(-10),
            KeyCode::PageDown => self.picker.move_by(10),
            KeyCode::Tab
            | KeyCode::Left
            | KeyCode::Right
            | KeyCode::Char('h')
            | KeyCode::Char('l') => self.picker.switch_group(),
            KeyCode::Enter | KeyCode::Char('e') => {
                let Some(entry) = self.picker.current() else {
                    return;
                };
                match entry.loaded.clone() {
                    Ok(l) if key.code == KeyCode::Enter => {
                        if let Err(e) = self.start(l) {
                            self.say(e, true);
                        }
                    }
                    Ok(l) => {
                        self.form = Some(Form::new(l));
                        self.form_from = Mode::Picker;
                        self.mode = Mode::Form;
                    }
                    Err(e) => self.say(e, true),
                }
            }
            KeyCode::Char('o') => {
                self.prompt = Some(Prompt {
                    kind: PromptKind::OpenPath,
                    text: String::new(),
                });
                self.listing = Some(crate::tui::complete::listing());
            }
            KeyCode::Esc => self.quit = true,
            _ => {}
        }
    }

    fn form_key(&mut self, key: KeyEvent) {
        let Some(form) = &mut self.form else { return };
        if form.confirm_discard {
            form.confirm_discard = false;
            if key.code == KeyCode::Char('y') {
                self.mode = self.form_from;
            }
            return;
        }
        if let Some(text) = &mut form.editing {
            match key.code {
                KeyCode::Enter => form.commit(),
                KeyCode::Esc => form.editing = None,
                KeyCode::Backspace => {
                    text.pop();
                }
                KeyCode::Char(c) => text.push(c),
                _ => {}
            }
            return;
        }
        match key.code {
            KeyCode::Up | KeyCode::Char('k') => form.move_by(-1),
            KeyCode::Down | KeyCode::Char('j') => form.move_by(1),
            KeyCode::PageUp => form.move_by(-10),
            KeyCode::PageDown => form.move_by(10),
            KeyCode::Enter => form.begin_edit(),
            KeyCode::Char(':') => {
                self.prompt = Some(Prompt {
                    kind: PromptKind::FormSet,
                    text: String::new(),
                })
            }
            KeyCode::Char('r') | KeyCode::Char('s') => {
                let loaded = form.current.clone();
                if let Err(e) = self.start(loaded) {
                    self.say(e, true);
                }
            }
            KeyCode::Esc if form.dirty() => form.confirm_discard = true,
            KeyCode::Esc => self.mode = self.form_from,
            _ => {}
        }
    }

    fn live_key(&mut self, key: KeyEvent) {
        let ended = self.not_steerable();
        let Some(run) = &mut self.live else {
            return self.go_back();
        };
        let paused = run.state.status.paused;
        match key.code {
            KeyCode::Char(' ')
            | KeyCode::Char('p')
            | KeyCode::Char('s')
            | KeyCode::Char('S')
            | KeyCode::Right
            | KeyCode::Char('l')
                if ended.is_some() =>
            {
                self.say(ended.unwrap_or_default(), true)
            }
            KeyCode::Char(' ') | KeyCode::Char('p') => run.send(if paused {
                Command::Resume
            } else {
                Command::Pause
            }),
            KeyCode::Char('s') | KeyCode::Right | KeyCode::Char('l') => run.send(Command::Step(1)),
            KeyCode::Char('S') => run.send(Command::Step(100)),
            KeyCode::Char('+') | KeyCode::Char('=') | KeyCode::Up | KeyCode::Char('k') => {
                self.scale_speed(true)
            }
            KeyCode::Char('-') | KeyCode::Down | KeyCode::Char('j') => self.scale_speed(false),
            KeyCode::Char('m') => self.toggle_max(),
            KeyCode::Char('[') => self.scale_wall(0, 1.0 / 1.1),
            KeyCode::Char(']') => self.scale_wall(0, 1.1),
            KeyCode::Char('{') => self.scale_wall(1, 1.0 / 1.1),
            KeyCode::Char('}') => self.scale_wall(1, 1.1),
            KeyCode::Char('g') => self.scale_gamma(0.5),
            KeyCode::Char('G') => self.scale_gamma(2.0),
            KeyCode::Char(':') => {
                self.prompt = Some(Prompt {
                    kind: PromptKind::Steer,
                    text: String::new(),
                })
            }
            KeyCode::Char('R') => self.toggle_recording(),
            KeyCode::Char('r') => {
                let loaded = run.state.loaded.clone();
                if let Err(e) = self.start(loaded) {
                    self.say(e, true);
                }
            }
            KeyCode::Char('e') => {
                self.form = Some(Form::new(run.state.loaded.clone()));
                self.form_from = Mode::Live;
                self.mode = Mode::Form;
            }
            KeyCode::Esc => self.go_back(),
            _ => {}
        }
    }

    fn replay_key(&mut self, key: KeyEvent) {
        let Some(r) = &mut self.replay else {
            return self.go_back();
        };
        match key.code {
            KeyCode::Char(' ') | KeyCode::Char('p') => r.playing = !r.playing && r.pos < r.last(),
            KeyCode::Right | KeyCode::Char('l') => r.step(1),
            KeyCode::Left | KeyCode::Char('h') => r.step(-1),
            KeyCode::Char(']') | KeyCode::PageDown => r.step(100),
            KeyCode::Char('[') | KeyCode::PageUp => r.step(-100),
            KeyCode::Home | KeyCode::Char('g') => r.seek(0),
            KeyCode::End | KeyCode::Char('G') => r.seek(usize::MAX),
            KeyCode::Char('+') | KeyCode::Char('=') => {
                r.speed = (r.speed + 1).min(PLAY_SPEEDS.len() - 1)
            }
            KeyCode::Char('-') => r.speed = r.speed.saturating_sub(1),
            KeyCode::Char(':') => {
                self.prompt = Some(Prompt {
                    kind: PromptKind::Jump,
                    text: String::new(),
                })
            }
            KeyCode::Esc => self.go_back(),
            _ => {}
        }
        if let Some(r) = &mut self.replay {
            r.refresh();
        }
    }

    fn prompt_key(&mut self, key: KeyEvent) {
        let Some(p) = &mut self.prompt else { return };
        match key.code {
            KeyCode::Tab if p.kind == PromptKind::OpenPath => {
                let (text, matches) = crate::tui::complete::complete(&p.text);
                p.text = text;
                self.listing = match matches.len() {
                    0 => Some("nothing there matches (folders, .toml, .mcap)".into()),
                    1 => None,
                    n => Some(format!("{n} match: {}", matches.join("  "))),
                };
            }
            KeyCode::Esc => {
                self.prompt = None;
                self.listing = None;
            }
            KeyCode::Backspace => {
                p.text.pop();
            }
            KeyCode::Char(c) => p.text.push(c),
            KeyCode::Enter => {
                let p = self.prompt.take().expect("prompt is open");
                self.message = None;
                self.listing = None;
                self.run_prompt(p);
            }
            _ => {}
        }
    }

    fn run_prompt(&mut self, p: Prompt) {
        let text = p.text.trim().to_string();
        match p.kind {
            PromptKind::OpenPath if text.ends_with(".mcap") => {
                let opened = match &self.hooks.open_recording {
                    Some(open) => open(&text).and_then(Replay::new),
                    None => Err("replay is not available in this build".into()),
                };
                match opened {
                    Ok(r) => {
                        self.replay = Some(r);
                        self.back = Some(Mode::Picker);
                        self.mode = Mode::Replay;
                    }
                    Err(e) => self.say(e, true),
                }
            }
            PromptKind::OpenPath => {
                if let Err(e) = self.picker.open(&text) {
                    self.say(e, true);
                }
            }
            PromptKind::Steer => self.steer_text(&text),
            PromptKind::FormSet => {
                // `pace=` is no scene key: it sets how fast the run will go.
                let pace = text
                    .split_once('=')
                    .filter(|(k, _)| k.trim().eq_ignore_ascii_case("pace"));
                if let Some((_, v)) = pace {
                    match crate::tui::speed::parse_pace(v) {
                        Ok(s) => {
                            self.speed = s;
                            self.before_max = s;
                            self.say(format!("runs start at {}", s.label("steps")), false);
                        }
                        Err(e) => self.say(e, true),
                    }
                } else if let Some(f) = &mut self.form {
                    f.assign(&text);
                }
            }
            PromptKind::Jump => {
                if let Some(Err(e)) = self.replay.as_mut().map(|r| r.jump(&text)) {
                    self.say(e, true);
                }
                if let Some(r) = &mut self.replay {
                    r.refresh();
                }
            }
        }
    }
}
