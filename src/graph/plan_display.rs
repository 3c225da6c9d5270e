//! The plan printed (`pipewright plan`): output, passes in file order with what each reads and writes (textures and
//! storage buffers), culled passes, textures, buffers, GPU textures with their lifetimes (numbered as the pass list
//! numbers passes) and memory.

use std::fmt;

use super::alias;
use super::plan::{Plan, PlannedPass, PlannedPassKind, TextureId, human_bytes};
use crate::shader::StorageAccess;

impl Plan {
    /// One line of the pass list: number in the file, name, kind, mips or repeats, what it reads and writes
    /// (textures, then storage buffers), workgroups, shader.
    fn pass_line(&self, pass: &PlannedPass) -> String {
        let (kind, groups) = match &pass.kind {
            PlannedPassKind::Scene { .. } => ("scene", String::new()),
            PlannedPassKind::Fullscreen => ("fullscreen", String::new()),
            PlannedPassKind::Compute { groups, .. } => {
                let counts: Vec<String> = groups.iter().map(|[x, y, z]| format!("{x}×{y}×{z}")).collect();
                ("compute", format!("  groups {}", counts.join(", ")))
            }
        };
        let name = |t: &TextureId| self.textures[t.0].name.clone();
        let mut reads: Vec<String> = pass.textures.iter().map(|t| name(&t.texture)).collect();
        if let PlannedPassKind::Compute { storage, .. } = &pass.kind {
            reads.extend(storage.iter().filter(|s| s.access != StorageAccess::Write).map(|s| name(&s.texture)));
        }
        let mut writes: Vec<String> = pass.writes.iter().map(name).collect();
        // Storage buffers after the textures: a read-only binding reads, a read_write one writes (and may read).
        for binding in &pass.buffers {
            let buffer = format!("{} (buffer)", self.buffers[binding.buffer.0].name);
            if binding.writable { writes.push(buffer) } else { reads.push(buffer) }
        }
        let repeat = match pass.targets.first() {
            Some(first) if first.level != pass.iteration(pass.repeat - 1).level => {
                format!(" mips {}→{}", first.level, pass.iteration(pass.repeat - 1).level)
            }
            Some(first) if first.level > 0 => format!(" mip {}", first.level),
            _ if pass.repeat > 1 => format!(" ×{}", pass.repeat),
            _ => String::new(),
        };
        format!(
            "  {:>2}. {:<16} {:<10}{:<5} reads [{}] writes [{}]{}  {}",
            pass.index + 1,
            pass.name,
            kind,
            repeat,
            reads.join(", "),
            writes.join(", "),
            groups,
            pass.shader.path.display()
        )
    }
}

impl fmt::Display for Plan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "output: {} at {}×{}",
            self.textures[self.output.0.0].name, self.output_size.0, self.output_size.1
        )?;
        writeln!(f, "passes:")?;
        for pass in &self.passes {
            writeln!(f, "{}", self.pass_line(pass))?;
        }
        for culled in &self.culled {
            writeln!(f, "  --  {:<16} culled: {}", culled.name, culled.reason)?;
        }
        writeln!(f, "textures:")?;
        for texture in &self.textures {
            if texture.physical.is_empty() {
                writeln!(f, "  {:<16} {:<14} unused: not allocated", texture.name, format!("{:?}", texture.format))?;
                continue;
            }
            let bytes: u64 = texture.physical.iter().map(|p| self.physical[p.0].bytes()).sum();
            let copies = if texture.physical.len() > 1 { " (ping-pong ×2)" } else { "" };
            let persistent = if texture.persistent { " persistent" } else { "" };
            let mips = if texture.mip_levels > 1 { format!(" {} mips", texture.mip_levels) } else { String::new() };
            writeln!(
                f,
                "  {:<16} {:<14} {:>5}×{:<5} {:>12}{}{}{}",
                texture.name,
                format!("{:?}", texture.format),
                texture.size.0,
                texture.size.1,
                human_bytes(bytes),
                mips,
                copies,
                persistent
            )?;
        }
        if !self.buffers.is_empty() {
            writeln!(f, "buffers:")?;
        }
        for buffer in &self.buffers {
            let state = if !buffer.used {
                " unused: not allocated"
            } else if buffer.spec.persistent {
                " persistent"
            } else {
                " zeroed every frame"
            };
            writeln!(
                f,
                "  {:<16} {:<14} ×{:<10} {:>12}{state}",
                buffer.name,
                format!("{:?}", buffer.spec.element),
                buffer.spec.length,
                human_bytes(buffer.bytes())
            )?;
        }
        let unused: Vec<&str> = self.uniforms.iter().filter(|u| !u.used).map(|u| u.name.as_str()).collect();
        if !unused.is_empty() {
            writeln!(f, "unused uniforms: {}", unused.join(", "))?;
        }
        let lifetimes = alias::lifetimes(self);
        writeln!(f, "GPU textures (lifetime: first and last pass using it, numbered as above; allocation):")?;
        for (index, physical) in self.physical.iter().enumerate() {
            // Numbered as the pass list numbers them (the file's order), not by position among surviving passes.
            let number = |position: usize| self.passes.get(position).map_or(position, |p| p.index) + 1;
            let span =
                lifetimes[index].map_or("unused".to_owned(), |(a, b)| format!("passes {}..={}", number(a), number(b)));
            writeln!(f, "  {:<18} {:<16} allocation {}", physical.label, span, self.allocation[index])?;
        }
        writeln!(f, "GPU texture memory:")?;
        let lines = [
            ("without reuse (one GPU texture per version)", self.per_version_bytes()),
            ("with ping-pong (one or two per texture)", self.unaliased_bytes()),
            ("with ping-pong and transient aliasing", self.total_bytes()),
        ];
        for (what, bytes) in lines {
            writeln!(f, "  {what:<46} {:>11} ({bytes} bytes)", human_bytes(bytes))?;
        }
        write!(f, "total GPU texture memory: {} ({} bytes)", human_bytes(self.total_bytes()), self.total_bytes())
    }
}
